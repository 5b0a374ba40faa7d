// Plain values: deep copies, rounding, clamping, 3-vectors and the colour
// conversions of the colour pickers. Imports nothing.

export const clone = (v) => (v === undefined ? undefined : JSON.parse(JSON.stringify(v)));
export const round = (v, digits = 5) => {
  const f = 10 ** digits;
  return Math.round(v * f) / f;
};
export const clamp = (v, lo, hi) => Math.min(hi, Math.max(lo, v));

// ---------------------------------------------------------------- vectors

export const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
export const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
export const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
export const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
export const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
export const len = (a) => Math.sqrt(dot(a, a));
export const norm = (a) => scale(a, 1 / (len(a) || 1));
export const vec = (v, fallback) => (Array.isArray(v) && v.length === 3 ? v.map(Number) : fallback);

// ---------------------------------------------------------------- colours

function srgbToLinear(c) {
  return c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4;
}
function linearToSrgb(c) {
  c = clamp(c, 0, 1);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * c ** (1 / 2.4) - 0.055;
}
/** A scene colour (a number or [r, g, b]) as a colour picker's hex. */
export function colorToHex(value) {
  const rgb = typeof value === 'number' ? [value, value, value] : Array.isArray(value) ? value : [0, 0, 0];
  return (
    '#' +
    rgb
      .slice(0, 3)
      .map((c) => Math.round(linearToSrgb(Number(c) || 0) * 255).toString(16).padStart(2, '0'))
      .join('')
  );
}
/** A colour picker's sRGB hex as a linear scene colour. */
export function hexToColor(hex) {
  const n = parseInt(hex.slice(1), 16);
  const rgb = [(n >> 16) & 255, (n >> 8) & 255, n & 255].map((b) => round(srgbToLinear(b / 255), 5));
  return rgb;
}
