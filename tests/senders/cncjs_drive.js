// Drives a cncjs server headless through its socket.io API, as its web page
// would: open the port, $$, load a job, run it, stop it with cncjs's Stop
// ('!' then 0x18), close, open again, run it again. Prints what cncjs reports
// and exits 0 when it reported Idle after each job, the pen off after M5, and
// no Alarm after Stop. Run by cncjs_by_hand.sh.
'use strict';
const fs = require('fs');
const jwt = require('jsonwebtoken');
const io = require('socket.io-client');

const [url, secret, port, jobPath] = process.argv.slice(2);
const job = fs.readFileSync(jobPath, 'utf8');
const token = jwt.sign({ id: '', name: 'penrelief' }, secret, { expiresIn: '1h' });
const socket = io.connect(url, { query: 'token=' + token });

let state = {};
let settings = {};
const failures = [];
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const active = () => (state.status || {}).activeState || '';
const spindle = () => ((state.parserstate || {}).modal || {}).spindle || '';
const log = (...a) => console.log(new Date().toISOString().slice(11, 23), ...a);

socket.on('Grbl:state', (s) => { state = s; });
socket.on('Grbl:settings', (s) => { settings = s; });
let sender = {};
socket.on('sender:status', (s) => { sender = s; });
socket.on('serialport:read', (line) => {
  if (/^(Grbl|ALARM|error|\[MSG)/.test(line)) log('read:', line.trim());
});

async function until(what, test, seconds) {
  for (let i = 0; i < seconds * 20; i++) {
    if (test()) return true;
    await sleep(50);
  }
  failures.push('timed out waiting for ' + what + ' (state ' + active() + ')');
  log('FAIL: timed out waiting for', what);
  return false;
}

function open() {
  return new Promise((resolve, reject) => {
    socket.emit('open', port, { controllerType: 'Grbl', baudrate: 115200 }, (err) => {
      if (err) reject(err);
      else resolve();
    });
  });
}

function close() {
  return new Promise((resolve) => socket.emit('close', port, () => resolve()));
}

async function runJob(label, stopAfterS) {
  sender = {};
  socket.emit('command', port, 'gcode:load', 'job.gcode', job);
  await sleep(300);
  log(label + ': gcode:start');
  socket.emit('command', port, 'gcode:start');
  await until('Run', () => active() === 'Run', 20);
  if (stopAfterS) {
    await sleep(stopAfterS * 1000);
    log(label + ': Stop (gcode:stop force: "!" then 0x18), state', active());
    socket.emit('command', port, 'gcode:stop', { force: true });
    await sleep(2000);
    log(label + ': after Stop, state', active());
    if (active() === 'Alarm') failures.push('Alarm after Stop');
    return;
  }
  // The job is done when cncjs's sender has every line answered and the
  // machine is Idle (a pen dwell is Idle too, GRBL times G4 at rest).
  await until('every line answered', () => sender.total > 0 && sender.received === sender.total,
              600);
  await until('Idle after the job', () => active() === 'Idle', 60);
  await sleep(1500);  // a few status reports after the job's M5 and M2
  log(label + ': after the job, state', active(), 'spindle', spindle(),
      'MPos', JSON.stringify((state.status || {}).mpos));
  if (active() !== 'Idle') failures.push(label + ': not Idle after the job');
  if (spindle() !== 'M5') failures.push(label + ': pen (spindle) not off after M5: ' + spindle());
}

socket.on('connect', async () => {
  try {
    log('connected to cncjs; opening', port);
    await open();
    await until('the controller', () => active() !== '', 20);
    log('open: state', active());
    socket.emit('command', port, 'gcode', '$$');
    await until('$$ settings', () => Object.keys(settings.settings || {}).length > 20, 10);
    log('$$:', Object.keys(settings.settings || {}).length, 'settings, $100 =',
        (settings.settings || {})['$100']);
    await runJob('job 1', 3);
    log('close the port');
    await close();
    await sleep(1000);
    log('reopen', port);
    settings = {};
    await open();
    // No banner comes from a plotter that stayed on: cncjs asks '?' and, at
    // its first status, reads $$ itself; it is ready once that is answered.
    await until('cncjs ready again ($$ read)', () => Object.keys(settings.settings || {}).length > 20, 20);
    log('reopened: state', active(), 'MPos', JSON.stringify((state.status || {}).mpos));
    if (active() === 'Alarm') failures.push('Alarm after reconnecting');
    await runJob('job 2', 0);
    await close();
  } catch (e) {
    failures.push(String(e));
  }
  log(failures.length ? 'FAILED: ' + failures.join('; ') : 'PASSED: connect, $$, job, Stop, reconnect, job');
  socket.close();
  process.exit(failures.length ? 1 : 0);
});
socket.on('error', (e) => {
  log('socket error', e);
  process.exit(2);
});
