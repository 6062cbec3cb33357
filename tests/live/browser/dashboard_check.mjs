// Loads the built-in dashboard in headless Chromium (Debian's, driven by playwright-core) and
// checks it the way a person would, through the page only (it knows nothing of the server behind
// it: the fake one of dashboard_fake_server or auv-live in a stack run):
//   1. the page connects; when no data has arrived yet, every panel says "no data yet" and its
//      canvas is blank (nothing drawn, in particular no zeros);
//   2. the path and thruster panels update --updates times, the simulated time advances;
//   3. a fault button opens the in-page confirmation "Inject NAME?"; Cancel closes it and sends
//      nothing; Confirm sends it and the server's status reply appears ("fault NAME injected…");
//   4. the screenshot (full page) is written;
//   5. with --new-run: prints {"phase":"new-run-ready"} and waits for the page's simulated time to
//      go back (whoever runs this restarts the stack behind the same server meanwhile) and for the
//      page to start over: a short path that grows again;
//   6. with --restart: prints {"phase":"restart-ready"} and waits for the page to show
//      "disconnected" and then to be live again with new path updates (whoever runs this stops
//      and restarts the server meanwhile).
// Any console error or uncaught exception of the page fails the check, and so does any message the
// page could not decode (a field missing or of another type than it expects); except, during the
// restart phase, the browser's own "WebSocket connection … failed" lines of the 1 s retries.
//
//   node dashboard_check.mjs --url URL --screenshot FILE [--fault NAME] [--timeout S]
//        [--updates N] [--expect-no-data] [--new-run] [--restart] [--profile DIR]
//
// Modules from NODE_PATH (install.sh). Prints one JSON line (the last line of stdout) with what it
// saw; exit 0 when every check passed, 1 when one failed (the JSON says which), 2 on usage errors.
import {createRequire} from 'node:module';
import fs from 'node:fs';
import path from 'node:path';

const require = createRequire(import.meta.url);  // resolves through NODE_PATH
const {chromium} = require('playwright-core');

const kChromium = '/usr/lib/chromium/chromium';

function usage(why) {
  console.error(`dashboard_check.mjs: ${why}\nusage: node dashboard_check.mjs --url URL --screenshot FILE [--fault NAME] ` +
                '[--timeout S] [--updates N] [--expect-no-data] [--new-run] [--restart] [--profile DIR]');
  process.exit(2);
}
function parseArgs(argv) {
  const o = {url: null, screenshot: null, fault: null, timeout: 60, updates: 5, expectNoData: false, newRun: false, restart: false, profile: null};
  for (let i = 0; i < argv.length; ++i) {
    const k = argv[i];
    if (k === '--expect-no-data') { o.expectNoData = true; continue; }
    if (k === '--restart') { o.restart = true; continue; }
    if (k === '--new-run') { o.newRun = true; continue; }
    const v = argv[++i];
    if (v === undefined) usage(`${k} needs a value`);
    if (k === '--url') o.url = v;
    else if (k === '--screenshot') o.screenshot = v;
    else if (k === '--fault') o.fault = v;
    else if (k === '--timeout') o.timeout = Number(v);
    else if (k === '--updates') o.updates = Number(v);
    else if (k === '--profile') o.profile = v;
    else usage(`unknown option ${k}`);
  }
  if (!o.url || !o.screenshot) usage('--url and --screenshot are required');
  if (!(o.timeout > 0)) usage('--timeout must be > 0 (seconds)');
  if (!(Number.isInteger(o.updates) && o.updates >= 1)) usage('--updates must be an integer >= 1');
  o.profile = path.resolve(o.profile || path.join(path.dirname(path.resolve(o.screenshot)), 'chromium-profile'));
  return o;
}
const opt = parseArgs(process.argv.slice(2));

const result = {ok: false, url: opt.url, no_data_seen: false, no_data_checked: false, path_points: 0, path_updates: 0,
                thruster_updates: 0, sim_time_first: null, sim_time_last: null, fault: null, fault_status: null,
                fault_cancel_sent_nothing: null, screenshot: null, new_run: null, restart: null, console_errors: [], reconnect_errors: 0,
                failed: null};
let phase = 'load';
const kRetryError = /WebSocket connection to .* failed/;

const attr = (page, name) => page.evaluate((n) => document.body.dataset[n] ?? null, name);
const numAttr = async (page, name) => Number(await attr(page, name)) || 0;

async function step(name, fn) {
  phase = name;
  try { return await fn(); } catch (e) {
    throw new Error(`${name}: ${e.message.split('\n')[0]}`);
  }
}

async function main() {
  fs.mkdirSync(opt.profile, {recursive: true});
  const browser = await chromium.launch({
    executablePath: kChromium,
    env: {...process.env, XDG_CONFIG_HOME: path.join(opt.profile, 'config'), XDG_CACHE_HOME: path.join(opt.profile, 'cache')},
  });
  try {
    const page = await browser.newPage({viewport: {width: 1400, height: 1000}});
    page.setDefaultTimeout(opt.timeout * 1000);
    page.on('console', (m) => {
      if (m.type() !== 'error') return;
      if (phase === 'restart' && kRetryError.test(m.text())) { ++result.reconnect_errors; return; }
      result.console_errors.push(`${phase}: ${m.text()}`);
    });
    page.on('pageerror', (e) => result.console_errors.push(`${phase}: uncaught ${e.message}`));

    await step('load', () => page.goto(opt.url, {waitUntil: 'load'}));
    await step('connect', () => page.waitForFunction(() => ['no-data', 'live'].includes(document.body.dataset.state)));

    // 1. No data yet: checked in one evaluation, so data arriving meanwhile cannot mix in.
    const nd = await step('no-data', () => page.evaluate(() => {
      if (document.body.dataset.state !== 'no-data') return {seen: false};
      const bad = [];
      for (const p of document.querySelectorAll('section.panel:not(#p-faults)')) {
        const msg = p.querySelector('.nodata');
        if (p.dataset.hasData !== 'false') bad.push(`${p.id} has data`);
        if (!msg || getComputedStyle(msg).display === 'none' || msg.textContent.trim() !== 'no data yet') bad.push(`${p.id} does not say "no data yet"`);
        for (const c of p.querySelectorAll('canvas')) {
          const px = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
          for (let i = 3; i < px.length; i += 4) if (px[i] !== 0) { bad.push(`${p.id} canvas has drawing`); break; }
        }
      }
      return {seen: true, bad, messages: Number(document.body.dataset.messages)};
    }));
    result.no_data_seen = nd.seen;
    if (nd.seen) {
      result.no_data_checked = true;
      if (nd.bad.length) throw new Error(`no-data: ${nd.bad.join('; ')}`);
    } else if (opt.expectNoData) {
      throw new Error('no-data: the page was already live when it connected (--expect-no-data)');
    }

    // 2. The path and thruster panels update several times and simulated time advances.
    await step('live', () => page.waitForFunction(() => document.body.dataset.state === 'live'));
    await step('updates', () => page.waitForFunction(() => Number(document.body.dataset.pathUpdates) >= 1 && document.body.dataset.lastSimTime !== ''));
    // Counted from here: the first look may already find several updates (a busy page).
    result.sim_time_first = Number(await attr(page, 'lastSimTime'));
    const path0 = await numAttr(page, 'pathUpdates'), thr0 = await numAttr(page, 'thrusterUpdates');
    await step('updates', () => page.waitForFunction(([p, t, n, t0]) => Number(document.body.dataset.pathUpdates) >= p + n &&
                                                      Number(document.body.dataset.thrusterUpdates) >= t + n &&
                                                      Number(document.body.dataset.pathPoints) >= 2 &&
                                                      Number(document.body.dataset.lastSimTime) > t0,
                                                      [path0, thr0, opt.updates, result.sim_time_first]));
    result.sim_time_last = Number(await attr(page, 'lastSimTime'));
    if (!(result.sim_time_last > result.sim_time_first)) throw new Error(`updates: sim time did not advance (${result.sim_time_first} → ${result.sim_time_last})`);

    // 3. Fault injection with its confirmation.
    const name = await step('fault', async () => {
      const sel = opt.fault ? `#fault-buttons button[data-fault="${opt.fault}"]` : '#fault-buttons button';
      const button = page.locator(sel).first();
      await button.waitFor({state: 'visible'});
      if (await button.isDisabled()) throw new Error('the fault button is disabled');
      const n = await button.getAttribute('data-fault');
      const dialog = page.locator('#confirm');
      const before = await attr(page, 'faultStatus');
      await button.click();
      await dialog.waitFor({state: 'visible'});
      const text = (await page.locator('#confirm-text').textContent()).trim();
      if (text !== `Inject ${n}?`) throw new Error(`the confirmation says "${text}", not "Inject ${n}?"`);
      await page.locator('#confirm-cancel').click();
      await dialog.waitFor({state: 'hidden'});
      result.fault_cancel_sent_nothing = (await attr(page, 'faultStatus')) === before;
      if (!result.fault_cancel_sent_nothing) throw new Error('Cancel changed the fault status');
      await button.click();
      await dialog.waitFor({state: 'visible'});
      await page.locator('#confirm-ok').click();
      await dialog.waitFor({state: 'hidden'});
      return n;
    });
    result.fault = name;
    await step('fault-reply', () => page.waitForFunction(() => (document.body.dataset.faultStatus || '') !== ''));
    result.fault_status = await attr(page, 'faultStatus');
    const shown = (await page.locator('#fault-status').textContent()).trim();
    if (!result.fault_status.startsWith(`fault ${name} injected`)) throw new Error(`fault-reply: the server answered "${result.fault_status}"`);
    if (shown !== result.fault_status) throw new Error(`fault-reply: the panel shows "${shown}", the reply was "${result.fault_status}"`);

    // 4. A few more updates after the fault, then the picture.
    const thrAfter = await numAttr(page, 'thrusterUpdates');
    await step('after-fault', () => page.waitForFunction((n) => Number(document.body.dataset.thrusterUpdates) >= n, thrAfter + opt.updates));
    result.path_points = await numAttr(page, 'pathPoints');
    result.path_updates = await numAttr(page, 'pathUpdates');
    result.thruster_updates = await numAttr(page, 'thrusterUpdates');
    await step('screenshot', () => page.screenshot({path: opt.screenshot, fullPage: true}));
    result.screenshot = path.resolve(opt.screenshot);

    // 5. A new run behind the same server: simulated time goes back, the page starts over.
    if (opt.newRun) {
      phase = 'new-run';
      const t = Number(await attr(page, 'lastSimTime'));
      const points = await numAttr(page, 'pathPoints');
      process.stdout.write(JSON.stringify({phase: 'new-run-ready'}) + '\n');
      await step('new-run', () => page.waitForFunction((t0) => document.body.dataset.lastSimTime !== '' &&
                                                       Number(document.body.dataset.lastSimTime) < t0 - 0.5, t));
      const before = await numAttr(page, 'pathUpdates');
      await step('new-run', () => page.waitForFunction((n) => Number(document.body.dataset.pathUpdates) >= n, before + opt.updates));
      result.new_run = {sim_time_before: t, path_points_before: points, sim_time: Number(await attr(page, 'lastSimTime')),
                        path_points: await numAttr(page, 'pathPoints')};
      if (!(result.new_run.path_points < points)) throw new Error(`new-run: the path did not start over (${points} → ${result.new_run.path_points} points)`);
    }

    // 6. The server goes away and comes back.
    if (opt.restart) {
      phase = 'restart';
      process.stdout.write(JSON.stringify({phase: 'restart-ready'}) + '\n');
      await step('restart', () => page.waitForFunction(() => document.body.dataset.state === 'disconnected'));
      const banner = (await page.locator('#conn').textContent()).trim();
      await step('restart', () => page.waitForFunction(() => document.body.dataset.state === 'live' && Number(document.body.dataset.pathUpdates) >= 2));
      phase = 'resumed';
      const before = await numAttr(page, 'pathUpdates');
      await step('resumed', () => page.waitForFunction((n) => Number(document.body.dataset.pathUpdates) >= n, before + opt.updates));
      result.restart = {banner, resumed: true, path_points: await numAttr(page, 'pathPoints'),
                        sim_time: Number(await attr(page, 'lastSimTime'))};
      if (banner !== 'disconnected — retrying') throw new Error(`restart: the banner said "${banner}"`);
      await page.screenshot({path: opt.screenshot.replace(/(\.png)?$/, '-restarted.png'), fullPage: true});
    }
    result.messages = await numAttr(page, 'messages');
    result.bad_messages = await numAttr(page, 'badMessages');
    result.draw_ms = Number(await attr(page, 'drawMs'));
    if (result.bad_messages) throw new Error(`decode: ${result.bad_messages} messages the page could not decode (${await page.locator('#bad').textContent()})`);
    if (result.console_errors.length) throw new Error(`console: ${result.console_errors.length} page errors`);
    result.ok = true;
  } finally {
    await browser.close();
  }
}

main().catch((e) => { result.failed = e.message; })
  .finally(() => {
    if (result.console_errors.length && result.ok) { result.ok = false; result.failed = 'console errors'; }
    process.stdout.write(JSON.stringify(result) + '\n');
    process.exit(result.ok ? 0 : 1);
  });
