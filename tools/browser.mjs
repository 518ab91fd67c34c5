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
