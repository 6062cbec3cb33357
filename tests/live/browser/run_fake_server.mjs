// The driver of ctest dashboard_fake_server: fake_server.mjs (a stand-in for auv-live) serves the
// dashboard; dashboard_check.mjs loads it in Chromium and checks no-data, updates and a fault
// injection; then the fake server starts a new run (the stack restarted behind it: simulated time
// back to 0) and the page must start over; then the fake server is stopped and started again on
// the same port and the page must show "disconnected" and resume. Every wait is on an event (a line of a child's output, a child's
// exit), never a fixed sleep.
//   node run_fake_server.mjs DASHBOARD_DIR WORK_DIR
// Exit 0 when every check passed, 1 otherwise (the reason on stderr).
import {spawn} from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import readline from 'node:readline';
import {fileURLToPath} from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const [dashboard, work] = process.argv.slice(2);
if (!dashboard || !work) { console.error('usage: node run_fake_server.mjs DASHBOARD_DIR WORK_DIR'); process.exit(2); }
const kFault = 'fault1';
const kTimeoutS = 60;

const problems = [];
const expect = (ok, what) => { if (!ok) problems.push(what); return ok; };
const children = new Set();

/// Starts node SCRIPT ARGS; calls onLine for each JSON line of its stdout; resolves `exited` with its code.
function start(script, args, logName, onLine) {
  const child = spawn(process.execPath, [path.join(here, script), ...args], {stdio: ['ignore', 'pipe', 'pipe']});
  children.add(child);
  const log = fs.createWriteStream(path.join(work, logName), {flags: 'a'});
  child.stderr.pipe(log);
  readline.createInterface({input: child.stdout}).on('line', (line) => {
    log.write(line + '\n');
    let m = null;
    try { m = JSON.parse(line); } catch (e) { return; }
    onLine(m);
  });
  child.exited = new Promise((resolve) => child.on('exit', (code, signal) => { children.delete(child); resolve(code ?? signal); }));
  return child;
}
function fakeServer(port, events) {
  let listening;
  const ready = new Promise((resolve) => { listening = resolve; });
  const child = start('fake_server.mjs', ['--static', dashboard, '--port-file', path.join(work, 'port'), '--port', String(port),
                                          '--delay', '3', '--speed', '2'], 'fake_server.log', (m) => {
    events.push(m);
    if (m.event === 'listening') listening(m.port);
  });
  return {child, ready: Promise.race([ready, child.exited.then((c) => { throw new Error(`fake_server exited (${c}) before listening`); })])};
}

async function main() {
  fs.mkdirSync(work, {recursive: true});
  for (const f of ['fake_server.log', 'check.log', 'port', 'dashboard.png', 'dashboard-restarted.png']) fs.rmSync(path.join(work, f), {force: true});
  const first = [], second = [];
  let server = fakeServer(0, first);
  const port = await server.ready;
  let result = null, restarted = null;
  const check = start('dashboard_check.mjs', ['--url', `http://127.0.0.1:${port}/`, '--screenshot', path.join(work, 'dashboard.png'),
                                              '--fault', kFault, '--timeout', String(kTimeoutS), '--expect-no-data', '--new-run', '--restart',
                                              '--profile', path.join(work, 'chromium-profile')], 'check.log', (m) => {
    if (m.phase === 'new-run-ready') {
      server.child.kill('SIGUSR1');  // the stack restarts behind the same server
    } else if (m.phase === 'restart-ready') {
      // Stop the server (the page sees the socket close), then a new one on the same port.
      restarted = (async () => {
        server.child.kill('SIGTERM');
        expect(await server.child.exited === 0, 'the first fake server did not exit 0 on SIGTERM');
        server = fakeServer(port, second);
        expect(await server.ready === port, 'the second fake server is not on the same port');
      })();
    } else if ('ok' in m) {
      result = m;
    }
  });
  const code = await check.exited;
  if (restarted) await restarted;
  server.child.kill('SIGTERM');
  await server.child.exited;

  if (!expect(result !== null, `dashboard_check printed no result (exit ${code}); see ${work}/check.log`)) return;
  console.log(JSON.stringify(result));
  expect(code === 0 && result.ok, `dashboard_check failed: ${result.failed}`);
  expect(result.no_data_checked, 'the no-data state was not checked');
  expect(result.path_points >= 2 && result.path_updates >= 5, `path: ${result.path_points} points, ${result.path_updates} updates`);
  expect(result.thruster_updates >= 5, `thrusters: ${result.thruster_updates} updates`);
  expect(result.sim_time_last > result.sim_time_first, 'simulated time did not advance on the page');
  expect(result.fault === kFault && String(result.fault_status).startsWith(`fault ${kFault} injected`), `fault status: ${result.fault_status}`);
  expect(result.fault_cancel_sent_nothing === true, 'Cancel in the confirmation sent something');
  expect(first.some((e) => e.event === 'fault' && e.name === kFault && e.ok), 'the fake server never received the fault request');
  expect(first.filter((e) => e.event === 'fault').length === 1, 'the fake server received the fault request more than once (Cancel sent it?)');
  expect(result.console_errors.length === 0, `page console errors: ${result.console_errors.join(' | ')}`);
  expect(first.some((e) => e.event === 'new-run'), 'the fake server never started a new run');
  expect(result.new_run && result.new_run.sim_time < result.new_run.sim_time_before, `new run: ${JSON.stringify(result.new_run)}`);
  expect(result.restart && result.restart.resumed && result.restart.banner === 'disconnected — retrying', `restart: ${JSON.stringify(result.restart)}`);
  expect(second.some((e) => e.event === 'client'), 'the page never connected to the restarted server');
  expect(fs.existsSync(path.join(work, 'dashboard.png')) && fs.statSync(path.join(work, 'dashboard.png')).size > 10000, 'no screenshot');
}

main().catch((e) => problems.push(e.message)).finally(() => {
  for (const c of children) c.kill('SIGKILL');
  for (const p of problems) console.error(`FAIL: ${p}`);
  if (!problems.length) console.log(`dashboard_fake_server: passed; screenshots in ${work}`);
  process.exit(problems.length ? 1 : 0);
});
