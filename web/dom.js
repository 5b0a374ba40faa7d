// The page's elements and the small helpers that fill and set its
// controls. Imports nothing.

export const $ = (id) => document.getElementById(id);

export function on(id, event, fn) {
  $(id).addEventListener(event, fn);
}

export function fillSelect(sel, items) {
  // items: [value, label] or value
  sel.replaceChildren(
    ...items.map((item) => {
      const [value, label] = Array.isArray(item) ? item : [item, item];
      return new Option(label, value);
    }),
  );
}

/** Selects `value` in `sel`, adding an option for a value the scene file
 * has that the page does not offer (kept as it is). */
export function setSelect(sel, value, label) {
  for (const o of [...sel.options]) if (o.dataset.custom) o.remove();
  const v = typeof value === 'string' ? value : JSON.stringify(value);
  if (![...sel.options].some((o) => o.value === v)) {
    const o = new Option(label || `${typeof value === 'string' ? value : v} (from the scene)`, v);
    o.dataset.custom = '1';
    sel.add(o);
  }
  sel.value = v;
}

/** Sets a range input and its `<output id="ID-out">`. */
export function setRange(id, value, text) {
  const el = $(id);
  el.value = String(value);
  const out = $(`${id}-out`);
  if (out) out.textContent = text ?? String(value);
}

export function enable(ids, on) {
  for (const id of ids) $(id).disabled = !on;
}
