// Headless Chromium for the page tests and the page benchmark: Debian's (never a downloaded
// one), with the flags that keep it off the network, and the static server for the page.
import { chromium } from 'playwright-core';
import { startServer } from './serve.mjs';

export const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';
export const ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

/** The server for `root` on a free port and a browser: { server, base (its URL), browser }. */
export async function launch(root) {
  const { server, url } = await startServer(root, 0);
  const browser = await chromium.launch({ executablePath: CHROMIUM, args: ARGS, headless: true });
  return { server, base: url, browser };
}

/**
 * A new page of `browser` at `url` that records what a test asserts on: console errors and
 * uncaught exceptions (`problems.console`), requests that leave `origin` (`problems.foreign`;
 * data: and blob: URLs are the page's own), and main-thread long tasks (`window.longTasks`).
 * `init`, a function, runs in the page before its own scripts (a test's instrumentation).
 */
export async function openPage(browser, url, { origin = url, viewport, init } = {}) {
  const page = await browser.newPage(viewport ? { viewport } : {});
  const problems = { console: [], foreign: [] };
  page.on('console', (m) => { if (m.type() === 'error') problems.console.push(m.text()); });
  page.on('pageerror', (e) => problems.console.push(e.message));
  page.on('request', (r) => {
    const u = r.url();
    if (!u.startsWith(origin) && !u.startsWith('data:') && !u.startsWith('blob:')) problems.foreign.push(u);
  });
  await page.addInitScript(() => {
    window.longTasks = [];
    new PerformanceObserver((list) => {
      for (const t of list.getEntries()) window.longTasks.push({ start: t.startTime, duration: t.duration });
    }).observe({ type: 'longtask', buffered: true });
  });
  if (init) await page.addInitScript(init);
  await page.goto(url);
  return { page, problems };
}
