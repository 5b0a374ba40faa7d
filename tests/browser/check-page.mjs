// Checks a page that `gloss gallery` wrote, as a reader's browser shows it:
//
//   node check-page.mjs DIR/index.html
//
// 1. The HTML is valid (html-validate's standard, a11y and document rule
//    sets: the HTML standard's content models, attributes and nesting; a
//    doctype, ordered headings, unique ids; every <img> with alt text).
// 2. Debian's headless Chromium opens it from its file:// URL and every
//    <img> has loaded (complete, naturalWidth > 0), nothing was logged as a
//    console error or thrown, no request failed and none left the page's
//    own files (the page is self-contained: no network).
// Exits 0 when all hold; otherwise prints every problem, one a line, and
// exits 1. scripts/browser-test runs it on a fresh gallery and on broken
// copies that it must refuse.

import { existsSync } from 'node:fs';
import { resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { HtmlValidate } from 'html-validate';
import { chromium } from 'playwright-core';
import { CHROMIUM, FLAGS } from './chromium.mjs';


function fail(problems) {
  for (const p of problems) console.error(`browser check: ${p}`);
  console.error(`browser check: FAILED (${problems.length} problem(s))`);
  process.exit(1);
}

async function validate(page) {
  const validator = new HtmlValidate({
    extends: ['html-validate:standard', 'html-validate:a11y', 'html-validate:document'],
  });
  const report = await validator.validateFile(page);
  return report.results.flatMap((r) =>
    r.messages.map((m) => `${page}:${m.line}:${m.column}: invalid HTML: ${m.message} (${m.ruleId})`),
  );
}

async function load(page) {
  const problems = [];
  const url = pathToFileURL(page).href;
  const browser = await chromium.launch({ executablePath: CHROMIUM, headless: true, args: FLAGS });
  try {
    const tab = await browser.newPage();
    tab.on('console', (m) => {
      if (m.type() === 'error') problems.push(`console error: ${m.text()}`);
    });
    tab.on('pageerror', (e) => problems.push(`script error: ${e.message}`));
    tab.on('request', (r) => {
      if (!/^(file|data):/.test(r.url())) problems.push(`the page asks the network for ${r.url()}`);
    });
    tab.on('requestfailed', (r) => problems.push(`request failed: ${r.url()} (${r.failure()?.errorText})`));
    const response = await tab.goto(url, { waitUntil: 'load' });
    if (!response || !response.ok()) problems.push(`cannot open ${url}`);
    const images = await tab.$$eval('img', (all) =>
      all.map((i) => ({ src: i.getAttribute('src'), ok: i.complete && i.naturalWidth > 0 })),
    );
    if (images.length === 0) problems.push('the page has no <img> at all');
    for (const i of images) if (!i.ok) problems.push(`picture did not load: ${i.src}`);
    console.log(`browser check: ${images.length} picture(s) on ${url}`);
  } finally {
    await browser.close();
  }
  return problems;
}

const arg = process.argv[2];
if (!arg) fail(['usage: node check-page.mjs DIR/index.html']);
const page = resolve(arg);
if (!existsSync(page)) fail([`no such page: ${page}`]);
if (!existsSync(CHROMIUM)) fail([`${CHROMIUM} is missing (apt-get install chromium)`]);
const problems = [...(await validate(page)), ...(await load(page))];
if (problems.length > 0) fail(problems);
console.log('browser check: passed (valid HTML, every picture loaded, no console error, no failed request)');
