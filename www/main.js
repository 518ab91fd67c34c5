// The main thread: takes the user's record, asks the worker to compute, draws what comes back.
// The page reports where it is on <body data-state>: idle, working, done, error; when done,
// window.gyrokit.report holds the analyze report shown (with the record's `table` summary) and
// window.gyrokit.settings the settings that produced it.
import initCharts, { plotLines, plotCorrelogram, plotAllan, plotGrid, kalibrYaml, filterConfig, convertNoiseModel } from './pkg/gyrokit.js';
import { columnFormatter, columnNotation, formatMean, formatMeasured, formatRounded, formatWithError } from './format.js';
import { jsonScript, offlineHtml, sourceFiles, withPayload } from './offline.js';
import { UNIT_TEXT, configModels, isIncrement, isSubsampled, knownUnit, rateUnitOf, roleOf, sanityChecks, summaryRows, unitsFor } from './imu.js';
import { HASHED_TEXT, compareIdentity, fileIdentity, short } from './identity.js';

const $ = (id) => document.getElementById(id);

// ---- the workers --------------------------------------------------------------------------

/** One computation worker: a request/reply channel with progress, and whether it is dead. */
class Computer {
  constructor() {
    this.pending = new Map();
    this.dead = false;
    this.worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
    this.ready = new Promise((resolve, reject) => {
      this.worker.addEventListener('message', ({ data }) => {
        if (data.type === 'ready') resolve();
        else if (data.type === 'fatal') reject(new Error(data.error));
      });
    });
    this.worker.addEventListener('message', ({ data }) => {
      const call = this.pending.get(data.id);
      if (!call) return;
      if (data.progress) {
        call.onProgress?.(data.progress);
        return;
      }
      this.pending.delete(data.id);
      if (data.ok) call.resolve(data.result);
      else call.reject(new Error(data.error));
    });
    this.worker.addEventListener('error', (event) => {
      // The worker itself failed (a script error, out of memory): it is unusable. Every call in
      // flight fails with a message that marks it fatal, so that its caller replaces the worker.
      event.preventDefault?.();
      const error = new Error(`the computation worker failed (${event.message || 'unknown error'})`);
      error.fatal = true;
      this.rejectAll(error);
      this.dead = true;
    });
  }

  /** Sends one request; resolves with its result or rejects with its error. */
  call(op, args, { onProgress, transfer = [] } = {}) {
    // Results kept from a run whose workers were replaced can no longer be asked for more.
    if (this.replaced) return Promise.reject(new Error(REPLACED));
    if (this.dead) {
      const error = new Error('the computation worker failed');
      error.fatal = true;
      return Promise.reject(error);
    }
    const id = nextId++;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject, onProgress });
      this.worker.postMessage({ id, op, args }, transfer);
    });
  }

  rejectAll(error) {
    for (const call of this.pending.values()) call.reject(error);
    this.pending.clear();
  }

  terminate() {
    this.worker.terminate();
    this.replaced = true;
    this.rejectAll(new Error('cancelled'));
  }
}

/** Why a worker of results still shown cannot compute more for them. */
const REPLACED = 'the workers that computed these results were replaced (a new file, or a cancel): press Analyse to compute them again';

let nextId = 1;
/** The workers: `pool[0]` holds the loaded record; the others, started once it is ready, get
 * copies of the columns of a multi-axis run. One per core, at most eight. */
let pool = [];
const POOL_SIZE = Math.max(1, Math.min(8, navigator.hardwareConcurrency || 2));
let coreReady;

/** Starts (or restarts, after a cancel or a failure) the first worker; the others are stopped,
 * and started again once the first is ready, so that a multi-axis run finds them loaded and
 * warmed up (the first holds the record alone until then). */
function startWorker() {
  for (const computer of pool) computer.terminate();
  const first = new Computer();
  pool = [first];
  coreReady = first.ready;
  coreReady.then(() => { if (pool[0] === first) workers(POOL_SIZE).catch(() => { /* started again when needed */ }); }, () => {});
  return coreReady;
}

/** At least `n` workers (bounded by the pool size), the new ones ready. */
async function workers(n) {
  while (pool.length < Math.min(n, POOL_SIZE)) pool.push(new Computer());
  await Promise.all(pool.map((c) => c.ready));
  return pool;
}

/** Sends one request to the worker that holds the record. */
function callWorker(op, args, options) {
  return pool[0].call(op, args, options);
}

/** Whether an error means a worker's wasm instance is dead (a trap: a Rust panic, running out
 * of memory) or the worker itself failed: after it, every call would fail the same way. */
function isFatal(error) {
  return Boolean(error?.fatal)
    || /unreachable|RuntimeError|out of memory|memory access out of bounds|recursive use of an object|worker failed/i
      .test(String(error?.message ?? error));
}

/** Loads `src` into the first worker. */
function loadInto(src) {
  return src.kind === 'file'
    ? callWorker('load', { file: src.file, options: src.options ?? {} })
    : callWorker('demo', { seed: src.seed, n: src.n, rate: src.rate });
}

/** Reads the current record into the (new) first worker again: null once it is back, else the
 * error, the record then dropped (not for a cancel, which reads it again itself). */
async function readAgain() {
  try {
    await coreReady;
    if (source) table = withLabels(await loadInto(source));
    return null;
  } catch (error) {
    if (error.message !== 'cancelled') source = null;
    return error;
  }
}

/** The previous record read again after the workers were replaced for a reading that failed:
 * '' when it is back, else a sentence for the error shown. */
async function reloadPrevious() {
  const error = await readAgain();
  return !error || error.message === 'cancelled' ? '' : ` The previous record could not be read again (${error.message}): load it again.`;
}

/** Replaces the workers and loads the current record into the new first one, so that the next
 * action works; says so in the returned sentence (appended to the error shown). */
async function recoverWorker() {
  startWorker();
  const error = await readAgain();
  if (!error) return ' The computation worker was restarted; the page is usable again.';
  if (error.message === 'cancelled') return ' The computation worker was restarted.'; // the cancel reads the record again
  return ` The computation worker was restarted, but the record could not be loaded again (${error.message}).`;
}

// ---- state --------------------------------------------------------------------------------

/** What is loaded: { kind: 'file', file } or { kind: 'demo', seed, n, rate }. */
let source = null;
/** Settings from a share link (or an opened report) of a file, applied once a file with the
 * same identity is loaded, or another one if the user chooses so. */
let pendingLinked = null;
/** Where pendingLinked came from, in words: 'share link' or 'report'. */
let pendingFrom = 'share link';
/** Each loaded File's identity (name, size, SHA-256), computed once, beside its reading. */
const identities = new WeakMap();

/** The identity of a File (see identity.js); without a hash (`sha256: null`) when it could not
 * be read for it. */
function identityOf(file) {
  if (!identities.has(file)) {
    identities.set(file, fileIdentity(file).catch((error) => ({
      name: file.name, bytes: file.size, sha256: null, hashError: error?.message ?? String(error),
    })));
  }
  return identities.get(file);
}
let table = null;
let shown = null; // { report, plots, settings, column, table, saved }
/** Every analysed axis of the last run: column label → { report, plots }. */
let results = {};
/** The record (table summary) that `results` were computed from. */
let resultsTable = null;
/** The record whose summary the table at the top shows. */
let summaryOf = null;
/** Bumped by every load, analysis and cancel: a reply for an older one is dropped, so that
 * `done` (and window.gyrokit.report) always belong to the last request. */
let generation = 0;
/** Set when an analysis with a share link's settings failed: the demo button then resets the
 * form to its defaults instead of failing the same way. */
let linkedFailed = false;
/** At most this many columns get a summary row and a checkbox (a file of 1e5 columns must not
 * block the main thread). */
const MAX_COLUMNS_SHOWN = 50;
/** The longest record per axis for the paper's whole method, and for the noise model alone: a
 * worker's wasm memory (about 2.2 GB in Chromium) holds about 86 and 34 bytes per sample at
 * the peak of each (measured; docs/benchmarks.md). Beyond them the page says so before it starts. */
const MAX_METHOD_SAMPLES = 30_000_000;
const MAX_NOISE_SAMPLES = 50_000_000;
const charts = {}; // id → SVG text of the last drawing

function setState(state) {
  const working = state === 'working';
  if (working && document.body.dataset.state !== 'working') startClock();
  if (!working) stopClock();
  document.body.dataset.state = state;
  $('cancel').hidden = !working;
  lockControls(working);
}

/** The controls outside the settings form that would start other work (a load, the demo, a
 * topic's reload): disabled while work runs, as is the whole form; Cancel stays usable. */
const LOAD_CONTROLS = ['file', 'demo', 'demo-seed', 's-topic'];

/** Disables (or enables again) what would start work that conflicts with the running one. The
 * form's column rows follow their fieldset; p, q and the criterion follow syncOrderInputs. */
function lockControls(busy) {
  for (const id of LOAD_CONTROLS) $(id).disabled = busy;
  $('s-columns').disabled = busy;
  for (const control of $('settings').elements) {
    if (control.closest('#s-columns') || ORDER_INPUTS.includes(control.id)) continue;
    control.disabled = busy;
  }
  syncOrderInputs();
}

/** When the current work started (performance.now()), and the timer that shows its elapsed
 * time every second, also while no progress arrives. */
let workStarted = 0;
let clock = null;

function startClock() {
  workStarted = performance.now();
  stopClock();
  $('elapsed').textContent = 'elapsed 0 s';
  $('elapsed').hidden = false;
  clock = setInterval(() => { $('elapsed').textContent = `elapsed ${formatElapsed(performance.now() - workStarted)}`; }, 1000);
}

function stopClock() {
  if (clock != null) clearInterval(clock);
  clock = null;
  $('elapsed').hidden = true;
}

/** A duration in ms as "12 s" or "2 min 05 s". */
function formatElapsed(ms) {
  const s = Math.floor(ms / 1000);
  return s < 60 ? `${s} s` : `${Math.floor(s / 60)} min ${String(s % 60).padStart(2, '0')} s`;
}

/** The table with `labels`: the column names made unique (`gx`, `gx (2)`), and `indexOf`, a
 * label → column index map. The worker is addressed by index; the page shows labels. */
function withLabels(t, sourceRef = source) {
  const seen = new Map();
  const labels = t.columns.map((name) => {
    const k = (seen.get(name) ?? 0) + 1;
    seen.set(name, k);
    return k === 1 ? name : `${name} (${k})`;
  });
  return { ...t, labels, indexOf: new Map(labels.map((label, i) => [label, i])), sourceRef };
}

/** Whether two table summaries are of the same record (a reload into a fresh worker gives a
 * new object for the same record). */
function sameSource(a, b) {
  return a != null && b != null && a.sourceRef === b.sourceRef;
}

/** The table summary without the page's own fields (as reports store it). */
function plainTable(t) {
  if (!t) return t;
  const { labels: _labels, indexOf: _indexOf, sourceRef: _sourceRef, ...rest } = t;
  return rest;
}

/** Hides the results of an earlier record (they must never sit under another record's summary). */
function clearResults() {
  resultsTable = null;
  noiseShown = null;
  $('fit-gmwm').disabled = true;
  resetGmwm();
  delete document.body.dataset.noise;
  for (const id of ['noise', 'prepare', 'identify', 'estimate', 'filter', 'allan', 'share']) $(id).hidden = true;
  $('axis-bar').hidden = true;
  $('kalibr').hidden = true;
  shown = null;
  results = {};
  showMethodFailures({});
  window.gyrokit.report = null;
  window.gyrokit.reports = {};
  window.gyrokit.settings = null;
}

function showStatus(text) {
  $('status').textContent = text;
}

function showError(text) {
  const box = $('error');
  box.textContent = text;
  box.hidden = false;
  setState('error');
}

function showProgress(fraction, text) {
  $('progress').hidden = false;
  // One decimal: the order grid's cells move it by less than a percent on a long record.
  $('progress').value = Math.round(1000 * fraction) / 10;
  showStatus(text);
}

// ---- loading ------------------------------------------------------------------------------

/** Loads a CSV or log File (or a report .json) and analyses it once its rate and units are
 * known. `options` are the reader's (a log's `topic`). */
async function loadFile(file, options, notRead = []) {
  if (/\.json$/i.test(file.name)) return importReport(file);
  await loadSource({ kind: 'file', file, options, notRead }, `Reading ${file.name} (${formatBytes(file.size)})…`);
}

/** The warning for files dropped with the one read: gyrokit reads one record at a time. */
function notReadWarning(name, notRead) {
  const list = notRead.map((n) => `“${n}”`).join(', ');
  return `${notRead.length + 1} files were dropped; only “${name}” was read (one record at a time). `
    + `Not read: ${list}. Drop each on its own to analyse it (for a sensor logger's one file per sensor, `
    + 'its noise model and config files then hold that sensor alone).';
}

async function loadDemo(seed, settings) {
  const rate = 100;
  await loadSource({ kind: 'demo', seed, n: 100_000, rate }, `Simulating the demo record (seed ${seed})…`, settings);
}

async function loadSource(next, message, presetSettings) {
  const gen = ++generation;
  setState('working');
  $('error').hidden = true;
  showStatus(message);
  const name = next.kind === 'file' ? next.file.name : `demo record (seed ${next.seed})`;
  $('link-check').hidden = true;
  // The file's identity is hashed beside its reading, for the share link and the link check.
  if (next.kind === 'file') identityOf(next.file).then((identity) => { next.identity = identity; });
  // Work still in flight for the previous record (the paper's method on its axes, a GMWM fit)
  // would hold this reading behind it for seconds: the workers are replaced, their replies being
  // stale anyway; should this reading fail, the previous record is read into them again.
  const replaced = pool.some((c) => c.pending.size > 0);
  if (replaced) startWorker();
  let preset;
  try {
    // A file loaded for a link (or report, or demo file) is read as the link's record was: with
    // its reader options (the log topic, a delimiter chosen), unless the page gives its own.
    if (next.kind === 'file' && next.options == null && presetSettings == null && pendingLinked?.reader != null) {
      next.readerFrom = pendingFrom;
      next.options = linkedReader(pendingLinked);
    }
    await coreReady;
    // After the bytes (a 1 GB log: seconds each): the workers' shares appended, the columns
    // described.
    const onProgress = ({ stage, done, total, rows }) => showProgress(stage === 'read' && total > 0 ? done / total : 1,
      stage === 'join' ? `Reading ${name}: joining the workers' shares…`
        : stage === 'describe' ? `Reading ${name}: describing its ${Number(rows).toLocaleString('en')} rows…`
          : `Reading ${name}: ${Math.round((100 * done) / total)} % of ${formatBytes(total)}…`);
    const loaded = await callWorkerFor(next, onProgress);
    if (gen !== generation) return;
    source = next;
    table = withLabels(next.notRead?.length > 0
      ? { ...loaded, warnings: [notReadWarning(next.file.name, next.notRead), ...(loaded.warnings ?? [])] }
      : loaded);
    renderTable(table, name);
    // A link's settings go to a file only once its identity is checked against the link's.
    const linked = presetSettings == null && next.kind === 'file' ? pendingLinked : null;
    if (linked) {
      showStatus(`${name}: checking that it is the file of the ${pendingFrom} (SHA-256)…`);
      const identity = await identityOf(next.file);
      if (gen !== generation) return;
      const { differences, unchecked } = compareIdentity(linked.source, identity);
      if (differences.length > 0) {
        fillSettings(table);
        $('progress').hidden = true;
        clearStaleOnAsk();
        askLinkChoice(linked, identity, differences);
        showStatus(`${name} is not the file of the ${pendingFrom}: choose below whether to apply its settings.`);
        setState('idle');
        document.body.dataset.needs = 'link';
        return;
      }
      pendingLinked = null;
      showLinkCheck(`${name} is the file of the ${pendingFrom} (${['name', 'size', 'content'].filter((part) => !unchecked.some((u) => u.startsWith(`the ${part}`))).join(', ')} match`
        + `${identity.sha256 ? `; SHA-256 ${HASHED_TEXT[identity.hashed]}` : ''}): the ${pendingFrom}'s settings are applied.`
        + `${unchecked.length > 0 ? ` Not checked: ${unchecked.join(', ')}.` : ''}`, []);
    }
    preset = presetSettings ?? linked ?? undefined;
    fillSettings(table, preset, presetSettings == null ? pendingFrom : 'share link');
  } catch (error) {
    // What was shown before stays shown; only the message and the state change.
    if (gen !== generation) return;
    $('progress').hidden = true;
    if (error.message === 'cancelled') return;
    const restarted = isFatal(error) ? await recoverWorker() : replaced ? await reloadPrevious() : '';
    if (gen !== generation) return;
    showStatus(`${name} could not be read.`);
    if (next.readerFrom) {
      // Never another topic (another IMU) in silence: the link's settings wait for its file.
      const from = next.readerFrom;
      showError(withNote(`${name} could not be read as the ${from} says (${readerText(pendingLinked?.reader)}): ${error.message}. `
        + `The ${from}'s settings are not applied.`, restarted));
      showLinkCheck(`This ${from} was made for a record read with ${readerText(pendingLinked?.reader)}; ${name} cannot be read so. `
        + `Load the ${from}'s file, or read ${name} without the ${from}:`, [
        [`Read ${name} without the ${from}'s settings`, () => {
          pendingLinked = null;
          loadFile(next.file);
        }],
      ], true);
      return;
    }
    // The reader's decimal-comma refusal names its `delimiter` option: here it is a button.
    const twoColumns = next.kind === 'file' && !next.options?.delimiter && error.message.includes(DELIMITER_ADVICE);
    showError(withNote(`${name}: ${twoColumns ? error.message.replace(DELIMITER_ADVICE, 'press “Read it as two columns” below') : error.message}`, restarted));
    if (twoColumns) {
      showLinkCheck(`If ${name} does hold two columns separated by ',' (not decimals), read it so:`, [
        ['Read it as two columns', () => loadFile(next.file, { ...next.options, delimiter: ',' }, next.notRead)],
      ]);
    } else if (next.kind === 'file' && !next.options?.onBadRow && BAD_ROW.test(error.message)) {
      // A bad cell (a logger's NaN, an empty field) or a ragged row: the reader can skip such
      // rows, and the table's warnings then name them; the time column shows the gaps.
      showLinkCheck(`${name} has a row that is not a row of numbers. The page can skip every such row and read the rest: `
        + 'the warnings then name the lines skipped, and the time stamps (if the file has them) show the gaps they leave.', [
        ['Skip the bad rows', () => loadFile(next.file, { ...next.options, onBadRow: 'skip' }, next.notRead)],
      ]);
    }
    return;
  }
  $('progress').hidden = true;
  // The analysis starts by itself only when nothing is left to ask.
  const check = readiness();
  if (check.missing.length > 0 || check.blocking.length > 0) {
    clearStaleOnAsk();
    showStatus(`${name}: ${check.missing.length > 0 ? `tell the page ${check.missing.join(' and ')}` : 'check the warnings below'}, then press Analyse.`);
    setState('idle');
    document.body.dataset.needs = check.missing.length > 0 ? 'input' : 'confirm';
    return;
  }
  await runAnalysis({ linked: preset != null, gmwm: preset?.gmwm });
}

/** The reader options a link (report, demo file) records, checked: null when it has none (an
 * older link: the file is read with the defaults, as it was then). */
function linkedReader(linked) {
  const reader = linked?.reader;
  if (reader == null) return null;
  if (!isPlain(reader)) throw new Error(`its reader options are not an object: ${JSON.stringify(reader)}`);
  for (const [key, value] of Object.entries(reader)) {
    if (!READER_OPTIONS.includes(key)) throw new Error(`its reader option “${key}” is not one this page passes (${READER_OPTIONS.join(', ')})`);
    if (typeof value !== 'string') throw new Error(`its reader option ${key}, ${JSON.stringify(value)}, is not text`);
  }
  return { ...reader };
}

/** The reader options the page may pass (and a link records): a log's topic, a CSV's
 * delimiter, a log's stamp. */
const READER_OPTIONS = ['topic', 'delimiter', 'stamp', 'onBadRow'];

/** The CSV reader's refusal of a data row it could skip with `onBadRow: 'skip'` (a cell that is
 * no number, a row of another width). */
const BAD_ROW = /^CSV line \d+(, column \d+ .*: expected a number|: \d+ fields?, but the header has)/;

/** Reader options in words: topic “imu”, delimiter “,”. */
function readerText(reader) {
  if (!isPlain(reader)) return 'reader options it does not give';
  return Object.entries(reader).map(([key, value]) => `${key} “${typeof value === 'string' ? value : JSON.stringify(value)}”`).join(', ');
}

/** The reader options the record shown was read with, for its link and report: those the page
 * passed, and a log's topic as the reader took it (by default the IMU topic with the most
 * samples), so that the link reads that topic again. Null for the demo, or a file read with
 * the defaults that has no topic. */
function readerUsed(t) {
  if (source?.kind !== 'file') return null;
  const used = Object.fromEntries(Object.entries(source.options ?? {}).filter(([key, value]) => READER_OPTIONS.includes(key) && value != null));
  if (typeof t?.topic === 'string') used.topic = t.topic;
  return Object.keys(used).length > 0 ? used : null;
}

/** The part of the reader's decimal-comma refusal that names the API's option. */
const DELIMITER_ADVICE = "give delimiter ',' to read two columns";

/** Says, in the box under the status line, what the link check found; `buttons` are
 * [text, action] pairs (none: a note that stays until the next load). */
function showLinkCheck(text, buttons, warn = false) {
  const box = $('link-check');
  box.classList.toggle('mismatch', warn);
  box.replaceChildren(element('p', {}, text), ...(buttons.length === 0 ? [] : [element('div', { class: 'actions' },
    ...buttons.map(([label, action], i) => {
      const button = element('button', { type: 'button', class: i === 0 ? 'button' : 'button secondary' }, label);
      button.addEventListener('click', action);
      return button;
    }))]));
  box.hidden = false;
}

/** A link (or report) of one file, and another file loaded: the page says how they differ and
 * lets the user choose; nothing runs until then. */
function askLinkChoice(linked, identity, differences) {
  const recorded = linked.source ?? {};
  const was = `“${recorded.name ?? 'a file'}”${Number.isFinite(recorded.bytes) ? ` (${formatBytes(recorded.bytes)}` : ' ('}`
    + `${typeof recorded.sha256 === 'string' ? `${Number.isFinite(recorded.bytes) ? ', ' : ''}SHA-256 ${short(recorded.sha256)}…` : ''})`;
  showLinkCheck(`This ${pendingFrom}'s settings were made for ${was.replace(' ()', '')}. The file loaded, “${identity.name}”, differs in ${differences.join(' and ')}. `
    + `Its settings were not applied: the form shows what was detected in this file${source?.readerFrom ? `, read as the ${pendingFrom} says (${readerText(source.options)})` : ''}.`, [
    [`Apply the ${pendingFrom}'s settings to this file`, () => {
      pendingLinked = null;
      $('link-check').hidden = true;
      delete document.body.dataset.needs;
      fillSettings(table, linked, pendingFrom);
      const check = readiness();
      if (check.missing.length > 0 || check.blocking.length > 0) {
        showStatus(`The settings are applied: ${check.missing.length > 0 ? `tell the page ${check.missing.join(' and ')}` : 'check the warnings below'}, then press Analyse.`);
        return;
      }
      runAnalysis({ linked: true, gmwm: linked.gmwm });
    }],
    ["Keep this file's own settings", () => {
      pendingLinked = null;
      $('link-check').hidden = true;
      delete document.body.dataset.needs;
      // Read with the link's reader options: read again with this file's own (the defaults).
      if (source?.kind === 'file' && source.readerFrom) {
        loadFile(source.file);
        return;
      }
      showStatus(`The ${pendingFrom}'s settings are dropped; ${identity.name} is analysed with the settings above when you press Analyse.`);
    }],
  ], true);
}

function callWorkerFor(next, onProgress) {
  return next.kind === 'file'
    ? loadFileSplit(next, onProgress)
    : callWorker('demo', { seed: next.seed, n: next.n, rate: next.rate });
}

/** Logs whose chunks an index lists: read by the workers side by side, each a share. */
const SPLIT_NAME = /\.(bag|mcap)$/i;
const MAX_SHARES = 4;

/** Loads a file into the first worker; a ROS bag or MCAP is read by all the workers, each a
 * share of its chunks, the first appending the others' (measured on two cores, three runs
 * each: a 1 GB zstd MCAP loaded in 7.2–8.5 s instead of 8.6–9.1 s). A share that fails is read
 * by the first worker itself. */
async function loadFileSplit(next, onProgress) {
  const args = { file: next.file, options: next.options ?? {} };
  // At most MAX_SHARES readers: the first holds the others' shares while it appends them.
  const helpers = SPLIT_NAME.test(next.file.name) && POOL_SIZE > 1
    ? await workers(POOL_SIZE).then((all) => all.slice(1, MAX_SHARES), () => [])
    : [];
  const first = pool[0];
  if (helpers.length === 0 || helpers.some((h) => h.dead)) return first.call('load', args, { onProgress });
  const token = nextId++;
  const of = helpers.length + 1;
  const loading = first.call('load', { ...args, split: { token, of } }, { onProgress });
  helpers.forEach((helper, i) => {
    const index = i + 1;
    helper.call('readShare', { ...args, index, of })
      .then((bytes) => first.call('shareIn', { token, index, bytes }, { transfer: bytes ? [bytes.buffer] : [] }),
        (error) => {
          // A trapped helper's instance is dead: the next multi-worker step replaces it.
          if (isFatal(error)) helper.dead = true;
          return first.call('shareIn', { token, index, bytes: null });
        })
      .catch(() => { /* the first worker was replaced: its reading is gone too */ });
  });
  return loading;
}

/** When the page asks before analysing a new record, the previous record's results go. */
function clearStaleOnAsk() {
  if (shown && !sameSource(shown.table, summaryOf)) clearResults();
}

// ---- settings -----------------------------------------------------------------------------

/** The labels of the columns that can be analysed (all but the time column). */
function numericColumns(t) {
  const time = t.timeColumn == null ? -1 : t.columns.indexOf(t.timeColumn);
  return t.labels.filter((_, i) => i !== time);
}

/** Role, axis and unit of each column as the reader detected them (the unit in the page's
 * names, null when the page has no such unit), and where each came from. */
function detected(t, i) {
  const reader = t.units?.[i] ?? null;
  const role = roleOf(t.roles?.[i] ?? null, reader);
  return { role, axis: t.axes?.[i] ?? null, unit: knownUnit(role, reader), readerUnit: reader };
}

/** Fills the form for table `t`: with `preset` settings (from `from`: a share link or a
 * report) where given, else what was detected. */
function fillSettings(t, preset, from = 'share link') {
  const s = preset ?? {};
  const columns = numericColumns(t);
  const shownColumns = columns.slice(0, MAX_COLUMNS_SHOWN);
  const listed = Array.isArray(s.columns) ? s.columns : (typeof s.column === 'string' ? [s.column] : null);
  const wanted = listed?.filter((c) => typeof c === 'string' && shownColumns.includes(c)) ?? [];
  const linkRoles = isPlain(s.roles) ? s.roles : {};
  const linkUnits = isPlain(s.units) ? s.units : {};
  const more = columns.length - shownColumns.length;
  const rows = shownColumns.map((label) => {
    const i = t.indexOf.get(label);
    const d = detected(t, i);
    const role = ['gyro', 'accel', 'other'].includes(linkRoles[label]) ? linkRoles[label] : d.role === 'time' ? 'other' : d.role;
    // A link's unit (or an old link's one rate unit) counts as the user's own choice.
    const linked = linkUnits[label] ?? (role === 'gyro' ? s.rateUnit : undefined);
    const unit = unitsFor(role).includes(linked) ? linked : d.unit;
    const checked = wanted.length > 0 ? wanted.includes(label) : (role === 'gyro' || role === 'accel');
    return columnRow(label, { ...d, role, unit }, checked, d);
  });
  $('s-columns').replaceChildren(element('legend', {}, 'Axes to analyse: role and unit of each column'), ...rows,
    ...(more > 0 ? [element('p', { class: 'meta' }, `The first ${MAX_COLUMNS_SHOWN} of ${columns.length} columns are offered; `
      + `${more} more are not shown.`)] : []));
  preferredAxis = typeof s.column === 'string' ? s.column : null;
  // Stamps whose unit nothing names: the link's (or report's) unit, else the user's choice.
  const asked = asksTimeUnit(t);
  const linkUnit = asked && Object.hasOwn(TIME_UNITS, s.timeUnit) ? s.timeUnit : '';
  $('time-unit-row').hidden = !asked;
  $('s-timeunit').value = linkUnit;
  $('time-unit-evidence').textContent = asked ? timeUnitEvidence(t) : '';
  const rate = s.rate ?? (linkUnit ? rateInUnit(t, linkUnit) : t.sampleRate);
  $('s-rate').value = typeof rate === 'number' && Number.isFinite(rate) ? String(rate) : '';
  $('rate-evidence').textContent = s.rate == null && linkUnit ? rateFromUnitEvidence(t, linkUnit, `the ${from}'s`)
    : rateEvidence(t, s.rate, from);
  // Stamps with gaps give no rate; their median step is offered, never used unasked.
  const offer = rate == null && t.medianRate > 0 ? t.medianRate : null;
  $('use-median-rate').hidden = offer == null;
  if (offer != null) $('use-median-rate').textContent = `Use ${formatNumber(offer)} Hz (the median step)`;
  if (s.difference != null) $('s-difference').value = String(s.difference);
  $('s-order').value = s.p != null ? 'fixed' : 'auto';
  if (s.p != null) $('s-p').value = String(s.p);
  if (s.q != null) $('s-q').value = String(s.q);
  if (s.criterion) $('s-criterion').value = s.criterion;
  if (s.method) $('s-method').value = s.method;
  $('s-longar').value = s.longArOrder ?? '';
  if (s.rho != null) $('s-rho').value = String(s.rho);
  $('s-r').value = typeof s.r === 'number' ? s.r : '';
  $('s-rsource').value = typeof s.r === 'string' ? s.r : '';
  $('s-guard').value = s.guard ?? 'floor';
  $('s-rfrac').value = String(s.rFraction ?? 0.1);
  // A select given a value it does not have shows nothing: back to its default.
  for (const id of ['s-criterion', 's-method', 's-guard', 's-rsource']) {
    const select = $(id);
    if (select.selectedIndex < 0) select.value = [...select.options].find((o) => o.defaultSelected)?.value ?? select.options[0]?.value ?? '';
  }
  syncOrderInputs();
  updateChecks();
}

const isPlain = (v) => v != null && typeof v === 'object' && !Array.isArray(v);

/** One column of the import step: analyse or not, its role, axis and unit, and what was
 * detected (shown, so that nothing is taken on trust). */
function columnRow(label, chosen, checked, found) {
  const box = element('input', { type: 'checkbox', value: label, 'aria-label': `analyse ${label}` });
  box.checked = checked;
  const role = element('select', { class: 'role', 'aria-label': `role of ${label}` },
    ...[['gyro', 'gyro (angular rate)'], ['accel', 'accelerometer'], ['other', 'other']]
      .map(([value, text]) => element('option', { value }, text)));
  role.value = chosen.role === 'time' ? 'other' : chosen.role;
  const unit = element('select', { class: 'unit', 'aria-label': `unit of ${label}` });
  const fillUnits = (value) => {
    const units = unitsFor(role.value);
    unit.replaceChildren(element('option', { value: '' }, units.length ? 'choose the unit' : '—'),
      ...units.map((u) => element('option', { value: u }, UNIT_TEXT[u])));
    unit.value = units.includes(value) ? value : '';
    unit.disabled = units.length === 0;
  };
  fillUnits(chosen.unit);
  const evidence = element('span', { class: 'evidence' }, columnEvidence(found));
  role.addEventListener('change', () => {
    fillUnits(null);
    // Naming a column a sensor axis means: analyse it.
    box.checked = role.value !== 'other';
    updateChecks();
  });
  unit.addEventListener('change', updateChecks);
  box.addEventListener('change', updateChecks);
  return element('div', { class: 'column-choice', 'data-column': label },
    element('label', { class: 'check' }, box, ` ${label}`), role, unit, evidence);
}

function columnEvidence(found) {
  const parts = [];
  if (found.role === 'gyro' || found.role === 'accel') parts.push(`detected: ${found.role === 'gyro' ? 'gyro' : 'accelerometer'}${found.axis ? ` ${found.axis}` : ''}`);
  if (found.unit) parts.push(`unit ${UNIT_TEXT[found.unit]} from the ${table?.format && table.format !== 'csv' ? 'message definition' : 'header'}`);
  else if (found.readerUnit) parts.push(`the header says “${found.readerUnit}”, a unit the page cannot use here`);
  else if (found.role === 'gyro' || found.role === 'accel') parts.push('unit not named in the header');
  if (isIncrement(found.role, found.unit)) parts.push('analysed as the rate Δ × the sample rate');
  return parts.join('; ');
}

/** The units a time column's stamps may be in, when the file does not say: seconds per unit. */
const TIME_UNITS = { s: 1, ms: 1e-3, us: 1e-6, ns: 1e-9 };
const TIME_UNIT_TEXT = { s: 's', ms: 'ms', us: 'µs', ns: 'ns' };

/** Whether the reader could not tell the unit of the time column's stamps (it assumed seconds,
 * or the name or the magnitude gives no known unit): the page then asks for it. */
function asksTimeUnit(t) {
  return t?.timeColumn != null && ['assumed', 'unknown'].includes(t.timeUnitSource);
}

/** The rate the stamps give in `unit`, when they are regular (the mean step as written). */
function rateInUnit(t, unit) {
  return t?.timeStepWritten > 0 && TIME_UNITS[unit] ? 1 / (t.timeStepWritten * TIME_UNITS[unit]) : null;
}

/** The evidence of the time-unit question: why it is asked, the mean step, and the rate each
 * unit would give. */
function timeUnitEvidence(t) {
  const why = t.timeUnitSource === 'assumed' ? `the time column “${t.timeColumn}” names no unit`
    : `the unit of the time column “${t.timeColumn}” is not known (see the warnings above)`;
  if (!(t.timeStepWritten > 0)) return `${why}, and its steps give no rate (see the warnings above): choose the unit, or enter the rate`;
  const rates = Object.keys(TIME_UNITS).map((u) => `in ${TIME_UNIT_TEXT[u]}: ${formatNumber(rateInUnit(t, u))} Hz`);
  return `${why}: its mean step is ${formatNumber(t.timeStepWritten)} as written; ${rates.join(', ')}. Choose the unit of its stamps`;
}

/** Where the rate comes from when the user (or a link) chose the stamps' unit. */
function rateFromUnitEvidence(t, unit, by = 'your') {
  const rate = rateInUnit(t, unit);
  if (rate == null) return `stamps in ${TIME_UNIT_TEXT[unit]} (${by} choice), but their steps give no rate (see the warnings above): enter it`;
  return `from the time column “${t.timeColumn}”, stamps in ${TIME_UNIT_TEXT[unit]} (${by} choice): mean step `
    + `${formatDuration(t.timeStepWritten * TIME_UNITS[unit])}, ${formatNumber(rate)} Hz`;
}

/** Where the sample rate comes from, in words. */
function rateEvidence(t, linkRate, from = 'share link') {
  // A tampered link's rate that is no number leaves the field empty: the page says so and asks.
  if (linkRate != null && !(typeof linkRate === 'number' && Number.isFinite(linkRate))) {
    return `the ${from}'s rate, “${(typeof linkRate === 'string' ? linkRate : JSON.stringify(linkRate)).slice(0, 40)}”, is not a number: enter the rate in Hz`;
  }
  if (linkRate != null) return `from the ${from} (${formatNumber(linkRate)} Hz)`;
  if (t.sampleRate != null && t.timeColumn != null) {
    const step = 1 / t.sampleRate;
    const unit = t.timeUnit ? ` (stamps in ${t.timeUnit}${t.timeStart != null ? `, from ${t.timeStart}` : ''})` : '';
    return `detected from the time column “${t.timeColumn}”${unit}: mean step ${formatDuration(step)}`;
  }
  if (t.sampleRate != null && t.source?.kind === 'demo') return 'the demo record is simulated at this rate';
  if (t.sampleRate != null) return 'detected from the stamps';
  if (asksTimeUnit(t)) return 'not derived: the unit of the time stamps is not known: choose it above, or enter the rate';
  if (t.medianRate > 0) {
    return `not derived: the stamps have gaps or run backwards (see the warnings above); their median step gives ${formatNumber(t.medianRate)} Hz. Enter the rate, or use that one`;
  }
  if (t.timeColumn != null) return `not derived from the time column “${t.timeColumn}” (see the warnings above): enter it`;
  return 'not detected (no time column): enter it';
}

function formatDuration(s) {
  if (s >= 1) return `${formatNumber(s)} s`;
  if (s >= 1e-3) return `${formatNumber(s * 1e3)} ms`;
  return `${formatNumber(s * 1e6)} µs`;
}

/** The axes chosen in the import step: { label, index, role, unit }. */
function chosenAxes() {
  return [...$('s-columns').querySelectorAll('.column-choice')].map((row) => ({
    label: row.dataset.column,
    index: table?.indexOf.get(row.dataset.column),
    checked: row.querySelector('input[type=checkbox]').checked,
    role: row.querySelector('select.role').value,
    unit: row.querySelector('select.unit').value || null,
  })).filter((c) => c.checked);
}

/** What is missing before an analysis may start, and the blocking sanity warnings. */
function readiness() {
  const axes = chosenAxes();
  const rate = Number($('s-rate').value);
  const missing = [];
  if ($('s-rate').value === '' || !(rate > 0)) {
    missing.push(asksTimeUnit(table) && $('s-timeunit').value === ''
      ? `the unit of the time column “${table.timeColumn}” (or the sample rate)` : 'the sample rate');
  }
  if (axes.length === 0) missing.push('which columns are gyro or accelerometer axes');
  else if (axes.some((c) => c.role === 'other')) missing.push('the role of each chosen column');
  else if (axes.some((c) => !c.unit)) missing.push(`the unit of ${axes.filter((c) => !c.unit).map((c) => `“${c.label}”`).join(', ')}`);
  const checks = missing.length > 0 || !table ? [] : sanityChecks({
    rate, rows: table.rows, warnings: table.warnings ?? [], timeColumn: table.timeColumn ?? null,
    columns: axes.map((c) => ({ ...c, mean: table.stats[c.index]?.mean, spread: table.spreads?.[c.index] ?? null })),
  });
  return { missing, checks, blocking: checks.filter((c) => c.blocking) };
}

/** Shows the sanity warnings for the current choices. */
function updateChecks() {
  const { checks } = readiness();
  $('checks').replaceChildren(...checks.map((c) => element('li', { class: c.blocking ? 'warn' : '' }, c.text)));
}

/** The axis a share link asks to show. */
let preferredAxis = null;
/** The unit of the time stamps the user chose for the analysis shown (the link keeps it, as it
 * keeps a rate entered by hand); null when the file named it. */
let timeUnitUsed = null;

/** The form's inputs that syncOrderInputs enables (by the order choice, and not while work runs). */
const ORDER_INPUTS = ['s-p', 's-q', 's-criterion'];

function syncOrderInputs() {
  const fixed = $('s-order').value === 'fixed';
  const busy = document.body.dataset.state === 'working';
  $('s-p').disabled = busy || !fixed;
  $('s-q').disabled = busy || !fixed;
  $('s-criterion').disabled = busy || fixed;
}

/** The settings of the form: the axes, and the `analyze` settings common to them. */
function readSettings() {
  const number = (id) => ($(id).value === '' ? null : Number($(id).value));
  const settings = {
    rate: number('s-rate'),
    difference: number('s-difference') ?? 1,
    criterion: $('s-criterion').value,
    method: $('s-method').value,
    rho: number('s-rho') ?? 0.5,
  };
  if ($('s-order').value === 'fixed') {
    settings.p = number('s-p');
    settings.q = number('s-q');
  }
  if (number('s-longar') != null) settings.longArOrder = number('s-longar');
  if (number('s-r') != null) settings.r = number('s-r');
  if ($('s-rsource').value) settings.r = $('s-rsource').value;
  settings.guard = $('s-guard').value;
  if (number('s-rfrac') != null) settings.rFraction = number('s-rfrac');
  return { axes: chosenAxes(), settings };
}

/** The `analyze` settings of one axis: the common ones and its unit. */
function axisSettings(settings, axis) {
  // Increments are analysed as the rates Δ·rate (the worker converts them first).
  const unit = rateUnitOf(axis.role, axis.unit);
  const increment = isIncrement(axis.role, axis.unit) ? { increment: axis.unit } : {};
  return axis.role === 'accel'
    ? { ...settings, sensor: 'accel', accelUnit: unit, ...increment }
    : { ...settings, rateUnit: unit, ...increment };
}

/** The values an analysis used, in sentences: printed with every result and export. */
function usedValues(settings, axes) {
  const rate = `sample rate ${formatNumber(settings.rate)} Hz (${$('rate-evidence').textContent})`;
  const units = axes.map((a) => `“${a.label}”: ${a.role === 'accel' ? 'accelerometer' : 'gyro'}, ${UNIT_TEXT[a.unit] ?? a.unit}${
    isIncrement(a.role, a.unit) ? `, analysed as the rate Δ × ${formatNumber(settings.rate)} Hz in ${UNIT_TEXT[rateUnitOf(a.role, a.unit)]}` : ''}`);
  // Gaps in the stamps: the samples are analysed as if one period apart all the same.
  const gaps = (table?.warnings ?? []).map(String).find((w) => /\bgaps \(a step over/.test(w));
  const where = gaps?.match(/\) at ([^;]+)/)?.[1];
  const joined = gaps ? [`the stamps have gaps${where ? ` at ${where}` : ''} (steps over 1.5 × the median step): the samples are analysed as one record, one period apart`] : [];
  return [rate, ...units, ...joined];
}

// ---- analysis -----------------------------------------------------------------------------

/** Runs every chosen axis, in parallel on the workers: first each axis's noise model (then
 * `data-noise="done"`), then the paper's whole method on each (then `data-state="done"`). */
/** Analyses the record with the form's settings; `gmwm` is a link's GMWM model ({ choice,
 * robust }), fitted again once the noise models are shown. */
async function runAnalysis({ linked = false, gmwm = null } = {}) {
  const gen = ++generation;
  const { axes, settings } = readSettings();
  const check = readiness();
  if (check.missing.length > 0) {
    showError(`Before the analysis, tell the page ${check.missing.join(' and ')}.`);
    return;
  }
  timeUnitUsed = asksTimeUnit(table) && $('s-timeunit').value ? $('s-timeunit').value : null;
  if (table.rows > MAX_NOISE_SAMPLES) {
    showError(`The record has ${table.rows} samples per axis; this page analyses at most ${MAX_NOISE_SAMPLES} `
      + '(the memory of a browser worker). Analyse a part of it (split the file), or decimate it.');
    return;
  }
  setState('working');
  $('fit-gmwm').disabled = true;
  delete document.body.dataset.needs;
  delete document.body.dataset.noise;
  $('error').hidden = true;
  const analysed = table;
  const used = usedValues(settings, axes);
  let current = axes[0].label;
  try {
    const computers = await assign(axes, analysed, gen);
    if (gen !== generation) return;
    // 1. The noise models, every axis.
    const noise = {};
    let finished = 0;
    showProgress(0, `Noise models: 0 of ${axes.length} axes…`);
    await Promise.all(computers.map(async ({ computer, mine }) => {
      for (const axis of mine) {
        current = axis.label;
        try {
          noise[axis.label] = await computer.call('noise', { index: axis.index, settings: axisSettings(settings, axis) });
        } catch (error) {
          // An axis the core refuses (a stuck sensor's constant record) has no curve and no
          // fit; the others go on, and the table and each config file name it with its error.
          if (isFatal(error) || error.message === 'cancelled' || axes.length === 1) throw error;
          if (gen !== generation) return;
          noise[axis.label] = { signal: 'raw', curve: emptyCurve(settings.rate), model: null, converted: null, note: error.message, lattice: null };
        }
        if (gen !== generation) return;
        finished += 1;
        showProgress(0.1 * (finished / axes.length), `Noise models: ${finished} of ${axes.length} axes…`);
      }
    }));
    if (gen !== generation) return;
    await chartsReady;
    if (gen !== generation) return;
    if (summaryOf !== analysed) renderTable(analysed, sourceName());
    renderNoise(noise, axes, used, settings.rate);
    noiseShown.plan = computers;
    noiseShown.settings = settings;
    $('fit-gmwm').disabled = false;
    document.body.dataset.noise = 'done';
    if (analysed.rows > MAX_METHOD_SAMPLES) {
      $('progress').hidden = true;
      showStatus(`The noise models of ${axes.length} axes are shown. The paper's whole method (ARMA, the four filters) `
        + `takes at most ${MAX_METHOD_SAMPLES} samples per axis in a browser worker; this record has ${analysed.rows}: `
        + 'analyse a part of it for that.');
      if (gmwm != null) await fitLinkedGmwm(gmwm);
      if (gen !== generation) return;
      setState('done');
      return;
    }
    // 2. The paper's method, every axis, each with its own progress.
    const next = {};
    const fraction = Object.fromEntries(axes.map((a) => [a.label, 0]));
    const stages = { prepare: 'preparing', identify: 'identifying the model', estimate: 'estimating',
      filter: 'filtering', compare: 'computing the Allan deviations', done: 'drawing' };
    const say = (label, stage) => {
      const total = axes.reduce((t, a) => t + fraction[a.label], 0) / axes.length;
      showProgress(0.1 + 0.9 * total, `The paper's method on “${label}”${axes.length > 1 ? ` (${axes.length} axes)` : ''}: ${stages[stage] ?? stage}…`);
    };
    // An axis the method cannot run on (a dead, constant axis, say) stops that axis only: the
    // others finish and the failure is named beside them. A crashed worker or a cancel stops all.
    const failed = {};
    await Promise.all(computers.map(async ({ computer, mine }) => {
      for (const axis of mine) {
        current = axis.label;
        try {
          next[axis.label] = await computer.call('analyze', { index: axis.index, settings: axisSettings(settings, axis) }, {
            onProgress: ({ stage, fraction: f }) => {
              if (gen !== generation) return;
              fraction[axis.label] = f;
              say(axis.label, stage);
            },
          });
        } catch (error) {
          if (isFatal(error) || error.message === 'cancelled' || axes.length === 1) throw error;
          if (gen !== generation) return;
          failed[axis.label] = error.message;
          fraction[axis.label] = 1;
          continue;
        }
        next[axis.label].computer = computer;
        next[axis.label].axis = axis;
        if (gen !== generation) return;
      }
    }));
    // A newer request (another click on Analyse, a new file, a cancel) owns the page now.
    if (gen !== generation) return;
    if (Object.keys(next).length === 0) {
      current = null;
      throw new Error(`The paper's method failed on every axis: ${
        Object.entries(failed).map(([label, message]) => `“${label}”: ${message}`).join('; ')}`);
    }
    // The link records the file's hash: it is computed beside the reading, and waited for here.
    if (source?.kind === 'file') source.identity = await identityOf(source.file);
    if (gen !== generation) return;
    // A link's GMWM model is fitted again before the results are shown: once done, the page
    // shows (and links) what the link's page did.
    if (gmwm != null) await fitLinkedGmwm(gmwm);
    if (gen !== generation) return;
    showResults(next, axes, settings, analysed, used, linked, failed);
  } catch (error) {
    if (gen !== generation) return;
    $('progress').hidden = true;
    if (error.message === 'cancelled') return;
    const restarted = isFatal(error) ? await recoverWorker() : '';
    if (gen !== generation) return;
    if (linked) linkedFailed = true;
    const cleared = shown && !sameSource(shown.table, summaryOf) ? clearStale() : '';
    showStatus(current === null ? 'The analysis stopped.' : `The analysis of “${current}” stopped.`);
    showError(withNote(current === null ? error.message : `Analysis of “${current}”: ${error.message}`, cleared + restarted));
  }
}

/** An Allan result with no points and no confidence, for an axis the core refused (drawn as
 * nothing, and not counted in the captions' interval level). */
function emptyCurve(rate) {
  return { kind: 'oadev', rate, tau: [], dev: [], error: [], count: [], alpha: [], alphaIdentified: [], alphaRange: [], edf: [], low: [], high: [], confidence: NaN };
}

/** The axes shared out over the workers (axis i on worker i mod the pool size); each worker
 * other than the first gets copies of its columns. */
async function assign(axes, analysed, gen) {
  // The pool may hold more workers than there are axes (all are started at page load).
  const computers = (await workers(axes.length)).slice(0, Math.max(1, axes.length));
  const plan = computers.map((computer, k) => ({ computer, mine: axes.filter((_, i) => i % computers.length === k) }));
  for (const { computer, mine } of plan.slice(1)) {
    const columns = [];
    for (const axis of mine) {
      if (gen !== generation) return plan;
      columns.push({ index: axis.index, data: await callWorker('column', { index: axis.index }) });
    }
    await computer.call('hold', { columns }, { transfer: columns.map((c) => c.data.buffer) });
  }
  void analysed;
  return plan;
}

/** Shows the paper's method's results once every axis has them (or has failed: `failed` maps
 * such an axis to its error, named above the results; its noise model stays shown). */
function showResults(next, axes, settings, analysed, used, linked, failed = {}) {
  const previous = { shown, results, resultsTable };
  results = next;
  resultsTable = analysed;
  const labels = axes.map((a) => a.label).filter((label) => label in next);
  showMethodFailures(failed);
  const axis = $('s-axis');
  axis.replaceChildren(...labels.map((c) => element('option', { value: c }, c)));
  axis.value = labels.includes(preferredAxis) ? preferredAxis : labels[0];
  $('axis-bar').hidden = labels.length < 2;
  try {
    showAxis(axis.value, settings, axes, used);
  } catch (error) {
    ({ shown, results, resultsTable } = previous);
    throw error;
  }
  $('x-csv').disabled = false;
  $('progress').hidden = true;
  linkedFailed = false;
  void linked;
  const report = results[axis.value].report;
  const lost = Object.keys(failed).length;
  showStatus(`${labels.length > 1 ? `${labels.length} axes` : `“${axis.value}”`}: ${report.raw.n} samples analysed; `
    + `“${axis.value}” shown, ARMA(${report.fit.p}, ${report.fit.q}).`
    + (lost ? ` The paper's method failed on ${lost} ${lost > 1 ? 'axes' : 'axis'} (named above the results).` : ''));
  setState('done');
}

/** Names the axes the paper's method failed on, each with its error (`window.gyrokit.failures`). */
function showMethodFailures(failed) {
  const entries = Object.entries(failed);
  window.gyrokit.failures = { ...failed };
  const note = $('method-failed');
  note.hidden = entries.length === 0;
  note.textContent = entries.length === 0 ? '' : `The paper's method could not run on ${
    entries.map(([label, message]) => `“${label}” (${message})`).join(', ')}: ${
    entries.length > 1 ? 'their' : 'its'} noise model above stands; the results below are of the other ${
    Object.keys(results).length > 1 ? 'axes' : `axis, “${Object.keys(results)[0]}”`}.`;
}

/** A message followed by further sentences (each starting with a space), with a full stop between. */
function withNote(message, note) {
  if (!note) return message;
  return `${message}${/[.!?]$/.test(message) ? '' : '.'}${note}`;
}

/** Clears results that belong to another record than the one loaded; returns the sentence
 * that says so. */
function clearStale() {
  clearResults();
  return ' The results of the previous record were cleared.';
}

/** Shows one analysed axis, and makes it the report and the link's axis. */
function showAxis(column, settings, axes, used) {
  const { report, plots } = results[column];
  render(report, plots, used);
  shown = { report, plots, settings, column, table: resultsTable, axes, used };
  const full = {
    ...settings,
    columns: axes.map((a) => a.label),
    roles: Object.fromEntries(axes.map((a) => [a.label, a.role])),
    units: Object.fromEntries(axes.map((a) => [a.label, a.unit])),
    ...(timeUnitUsed ? { timeUnit: timeUnitUsed } : {}),
    ...(readerUsed(resultsTable) ? { reader: readerUsed(resultsTable) } : {}),
    column,
    source: describeSource(),
    ...(noiseShown?.gmwm && noiseShown.settings === settings ? { gmwm: linkedGmwmOf(noiseShown.gmwm) } : {}),
  };
  window.gyrokit.report = { ...report, table: plainTable(resultsTable), column, used };
  window.gyrokit.reports = Object.fromEntries(Object.entries(results).map(([c, r]) => [c, r.report]));
  window.gyrokit.settings = full;
  updateShareLink(full);
}

function sourceName() {
  if (!source) return 'the record';
  return source.kind === 'file' ? source.file.name : `demo record (seed ${source.seed})`;
}

/** What the share link and the report record of the record: the demo's seed, or a file's
 * identity (name, size, SHA-256 and what was hashed; never its data). */
function describeSource() {
  if (!source) return null;
  if (source.kind === 'demo') return { kind: 'demo', seed: source.seed, n: source.n, rate: source.rate };
  const { sha256 = null, hashed = null } = source.identity ?? {};
  return { kind: 'file', name: source.file.name, bytes: source.file.size, ...(sha256 ? { sha256, hashed } : {}) };
}

// ---- drawing ------------------------------------------------------------------------------

const chartsReady = initCharts();

/** A log's IMU topics, when it has several: the one read, and the others to choose from. */
function renderTopics(t) {
  const topics = (t.topics ?? []).filter((x) => x.imu);
  $('topic-row').hidden = topics.length < 2;
  $('s-topic').replaceChildren(...topics.map((x) => element('option', { value: x.name },
    `${x.name} (${x.type}, ${x.samples ?? x.count} samples${x.rate ? `, ${formatNumber(x.rate)} Hz` : ''})`)));
  if (t.topic) $('s-topic').value = t.topic;
}

/** What was checked of an MCAP's chunks (the chunks read): whether the CRCs were checked. */
function integrityText(integrity) {
  if (!integrity) return '';
  const { crcChecked: checked, crcAbsent: absent, crcUnchecked: unchecked } = integrity;
  const chunks = (n) => `${n} chunk${n === 1 ? '' : 's'}`;
  const parts = [];
  if (checked) parts.push(`CRC-32 checked on ${chunks(checked)}`);
  if (absent) parts.push(`${chunks(absent)} without a CRC (not checked)`);
  if (unchecked) parts.push(`${chunks(unchecked)} read without checking their CRC`);
  return ` · ${parts.length ? parts.join(', ') : 'no chunks (no CRC to check)'}`;
}

/** The variances the driver states in its sensor_msgs/Imu covariances (their diagonals). */
function statedText(stated) {
  if (!stated) return '';
  const sensors = [['gyro', 'gyro', '(rad/s)²'], ['accel', 'accelerometer', '(m/s²)²']];
  const parts = sensors.filter(([key]) => stated[key]).map(([key, label, unit]) => {
    const { min, max } = stated[key];
    const axes = ['x', 'y', 'z'].map((axis, i) => `${axis} ${formatNumber(min[i])}${min[i] === max[i] ? '' : `–${formatNumber(max[i])}`}`);
    return `${label} ${axes.join(', ')} ${unit}`;
  });
  return ` · variances the driver states (covariance diagonal): ${parts.join('; ')}`;
}

function renderTable(t, name) {
  const rate = t.sampleRate != null ? `${formatNumber(t.sampleRate)} Hz`
    : asksTimeUnit(t) ? 'not known (the unit of the time stamps is asked below)' : 'not detected';
  const time = t.timeColumn == null ? 'none' : `“${t.timeColumn}”`;
  const kind = { ros1: 'ROS 1 bag', mcap: 'MCAP log', ulog: 'PX4 ULog', 'ros2-db3': 'ROS 2 bag (SQLite)' }[t.format];
  const layout = { euroc: 'EuRoC / ASL', kalibr: 'Kalibr CSV', 'sensor-logger': 'sensor-logger app', phyphox: 'phyphox', px4: 'PX4 ulog2csv' }[t.layout];
  $('table-meta').textContent = `${name}: ${kind ? `${kind}, topic “${t.topic}”, ` : ''}${layout ? `${layout} layout, ` : ''}`
    + `${t.rows} rows · time column ${time} · sample rate ${rate}${integrityText(t.integrity)}${statedText(t.statedVariance)}`;
  $('warnings').replaceChildren(...(t.warnings ?? []).slice(0, MAX_COLUMNS_SHOWN)
    .map((text) => element('li', { class: isSubsampled(String(text)) ? 'warn' : '' }, String(text))));
  summaryOf = t;
  const fields = ['n', 'mean', 'variance', 'std', 'min', 'max', 'skewness', 'kurtosis'];
  const labels = t.labels ?? t.columns;
  const timeIndex = t.timeColumn == null ? -1 : t.columns.indexOf(t.timeColumn);
  // One notation per column; a mean, skewness or kurtosis below rounding is 0 (< its
  // tolerance; the cell's title holds the value): the skewness of a time column's even steps
  // is −2e-16 of rounding.
  const shownStats = t.stats.slice(0, MAX_COLUMNS_SHOWN).map((s) => s ?? {});
  const spreadOf = { mean: (s) => s.std, skewness: () => 1, kurtosis: () => 1 };
  const rounded = (field, s) => spreadOf[field] && formatRounded(s[field], spreadOf[field](s), String) !== String(s[field]);
  const formats = Object.fromEntries(fields.map((field) => [field,
    columnFormatter(shownStats.filter((s) => !rounded(field, s)).map((s) => s[field]))]));
  const rows = labels.slice(0, MAX_COLUMNS_SHOWN).map((column, i) => {
    const stats = t.stats[i] ?? {};
    const label = i === timeIndex ? `${column} (time)` : column;
    const write = (field) => (spreadOf[field]
      ? formatRounded(stats[field], spreadOf[field](stats), formats[field], '')
      : formats[field](stats[field]));
    const cells = fields.map((field) =>
      element('td', { 'data-field': field, 'data-value': String(stats[field]), title: String(stats[field]) },
        field === 'n' ? String(stats.n) : write(field)));
    return element('tr', { 'data-column': column }, element('th', { scope: 'row' }, label), ...cells);
  });
  const more = labels.length - MAX_COLUMNS_SHOWN;
  if (more > 0) {
    rows.push(element('tr', { class: 'more' }, element('td', { colspan: String(fields.length + 1) },
      `… and ${more} more columns (${labels.length} in all), not shown.`)));
  }
  $('summary').tBodies[0].replaceChildren(...rows);
  stackable($('summary'));
  renderTopics(t);
  $('columns').hidden = false;
}

/** The unit of a report's samples, as written on the page. */
function sampleUnit(s) {
  const u = s.sensor === 'accel' ? s.accelUnit : s.rateUnit;
  return UNIT_TEXT[u] ?? u;
}

function render(report, plots, used = []) {
  const s = report.settings;
  const unit = sampleUnit(s);
  $('used').replaceChildren(...used.map((line) => element('li', {}, line)));
  const width = Math.min(1100, Math.max(320, document.querySelector('main').clientWidth - 8));

  // Prepare.
  const t = report.tests;
  const verdict = (ok, yes, no) => element('span', { class: ok ? 'good' : 'warn' }, ok ? yes : no);
  // One notation per column (a mean below rounding is written 0 and does not count).
  const described = [['raw record', report.raw], [`after ${s.difference} difference(s), mean removed`, report.prepared]];
  const column = (key) => columnFormatter(described.map(([, d]) => d[key]));
  const meanOf = columnFormatter(described.map(([, d]) => d.mean).filter((v, i) => formatMean(v, described[i][1].variance, String) === String(v)));
  const [variance, std, skewness, kurtosis] = ['variance', 'std', 'skewness', 'kurtosis'].map(column);
  // The raw record's ADF and KPSS: whether the difference was needed (absent in a report saved
  // before they were run; the same as the prepared series' without a difference).
  const raw = s.difference > 0 ? t.raw : null;
  const statistic = columnFormatter([t.adf, t.kpss, t.jarqueBera, t.ljungBox, ...(raw ? [raw.adf, raw.kpss] : [])].map((x) => x.statistic));
  // ADF and KPSS run on the values the model is fitted on (statsmodels' defaults otherwise).
  const fitted = Math.min(report.prepared.n, s.fitSamples);
  const adfRow = (adf, on, yes, no) => [element('span', {}, 'ADF (null: unit root)', element('br', {}),
    element('small', {}, `lag ${adf.usedLag} by AIC, of ≤ ${adf.maxLag}${adf.usedLag === adf.maxLag ? ' (the bound)' : ''}`)),
  on, statistic(adf.statistic), formatTestP(adf), verdict(adf.pValue < 0.05, yes, no)];
  const kpssRow = (kpss, on, no) => [element('span', {}, 'KPSS (null: stationary)', element('br', {}), element('small', {}, `${kpss.lags} lags`)),
    on, statistic(kpss.statistic), formatTestP(kpss), verdict(kpss.pValue > 0.05, 'stationarity not rejected', no)];
  const rawOn = raw ? `the raw record: first ${Math.min(report.raw.n, s.fitSamples)} values` : '';
  $('prepare-body').replaceChildren(
    tableOf(['series', 'n', 'mean', 'variance', 'std', 'skewness', 'kurtosis'], described
      .map(([name, d]) => [name, String(d.n), formatMean(d.mean, d.variance, meanOf), variance(d.variance), std(d.std),
        skewness(d.skewness), kurtosis(d.kurtosis)]), 'The record before and after preparing'),
    tableOf(['test', 'on', 'statistic', 'p-value', 'verdict'], [
      ...(raw ? [adfRow(raw.adf, rawOn, 'stationary already (unit root rejected)', 'a unit root is not rejected: a difference is needed'),
        kpssRow(raw.kpss, rawOn, 'not stationary: a difference is needed')] : []),
      adfRow(t.adf, `prepared: first ${fitted} values`, 'stationary (unit root rejected)', 'a unit root is not rejected'),
      kpssRow(t.kpss, `prepared: first ${fitted} values`, 'not stationary'),
      ['Jarque–Bera (null: normal)', `prepared: all ${report.prepared.n} values`, statistic(t.jarqueBera.statistic), formatP(t.jarqueBera.pValue),
        verdict(t.jarqueBera.pValue > 0.05, 'normal', 'not normal')],
      ['Ljung–Box, 10 lags (null: white)', `prepared: all ${report.prepared.n} values`, statistic(t.ljungBox.statistic), formatP(t.ljungBox.pValue),
        verdict(t.ljungBox.pValue < 0.05, 'correlated: a model is worth fitting', 'white')],
    ], raw ? 'Tests of the raw record and the prepared series' : 'Tests of the prepared series'),
    s.difference > 0 ? element('p', { class: 'meta', id: 'raw-verdict' }, rawRecordVerdict(t.raw, s.difference)) : null,
  );

  // Identify.
  const half = Math.max(300, Math.floor((width - 24) / 3));
  // The band kinds (docs/api.md): the ACF's widens with the lags below it, the PACF's does not.
  draw('acf-plot', plotCorrelogram(Float64Array.from(report.acf.values), Float64Array.from(report.acf.band),
    { width: half, height: 240, yLabel: 'ACF' }), `ACF of the prepared series; band: 95 % Bartlett, ±1.96·√((1 + 2 Σ r²)/N) over the lags below`,
  correlogramText('ACF', report.acf, 'Bartlett band'));
  draw('pacf-plot', plotCorrelogram(Float64Array.from(report.pacf.values), Float64Array.from(report.pacf.band),
    { width: half, height: 240, yLabel: 'PACF' }), 'PACF of the prepared series; band: ±1.96/√N',
  correlogramText('PACF', report.pacf, '±1.96/√N band'));
  if (report.grid) {
    const criterion = s.criterion.toUpperCase();
    const values = report.grid[s.criterion];
    const failures = report.grid.failures ?? [];
    const { nearTies } = gridOrders(values);
    // The cells write Δ from the lowest: criteria of 1e5 written whole would read alike.
    draw('grid-plot', plotGrid(values, Uint32Array.from([report.fit.p, report.fit.q]), { width: half, height: 240, cells: 'delta' }),
      [`${criterion} minus its lowest (Δ) over (p, q), lighter where lower; outlined: ARMA(${report.fit.p}, ${report.fit.q})`,
        nearTies.length || failures.length ? element('ul', { class: 'grid-notes' },
          nearTies.length ? element('li', {}, `Within 2 of the lowest, so not clearly worse: ${nearTies.map(({ p, q, delta }) => `ARMA(${p}, ${q}) ${formatDelta(delta)}`).join(', ')}.`) : null,
          ...failures.map(({ p, q, message }) => element('li', { class: 'warn' }, `ARMA(${p}, ${q}) failed: ${String(message).replace(/\.$/, '')}.`))) : null],
      gridText(criterion, values, report.fit, failures));
  } else {
    $('grid-plot').replaceChildren(element('figcaption', {}, `Order fixed at ARMA(${report.fit.p}, ${report.fit.q}).`));
  }

  // Estimate.
  const f = report.fit;
  const se = f.stdErrors ?? [];
  // φ and θ have no unit; σ², the innovations' variance, is in the samples' unit squared (as R).
  const names = [...f.ar.map((_, i) => `φ${sub(i + 1)}`), ...f.ma.map((_, i) => `θ${sub(i + 1)}`), `σ², (${unit})²`];
  const values = [...f.ar, ...f.ma, f.sigma2];
  const residualStatistic = columnFormatter([f.residualLjungBox.statistic, f.residualJarqueBera.statistic]);
  $('estimate-body').replaceChildren(
    element('p', { class: 'meta' }, `ARMA(${f.p}, ${f.q}) by ${f.method}, on ${f.samples} samples; `
      + `log-likelihood ${formatNumber(f.logLikelihood)}, AIC ${formatNumber(f.aic)}, BIC ${formatNumber(f.bic)}`
      + (f.converged ? '' : ` — ${modelProblem(f)}`)),
    // Each estimate to the digit of its standard error's second figure, one notation per column.
    tableOf(['parameter', 'estimate', 'standard error'], (() => {
      const notation = columnNotation(values);
      const errorNotation = columnNotation(se.filter((v) => v != null));
      return names.map((n, i) => {
        const shown = formatWithError(values[i], se[i] ?? NaN, formatNumber, notation, errorNotation);
        return [n, shown.value, shown.error];
      });
    })(), 'The model parameters'),
    // Why a standard error is "—" (a residual method gives none; an MLE on the boundary, or one
    // whose information matrix is not positive definite, has none that holds).
    ...(f.stdErrorsNote && (f.stdErrors == null || values.some((_, i) => se[i] == null))
      ? [element('p', { class: 'meta' }, `No standard errors: ${String(f.stdErrorsNote).replace(/\.$/, '')}.`)] : []),
    tableOf(['residual test', 'statistic', 'p-value', 'verdict'], [
      ['Ljung–Box (null: white)', residualStatistic(f.residualLjungBox.statistic), formatP(f.residualLjungBox.pValue),
        verdict(f.residualLjungBox.pValue > 0.05, 'white: the model took up the correlation', 'still correlated')],
      ['Jarque–Bera (null: normal)', residualStatistic(f.residualJarqueBera.statistic), formatP(f.residualJarqueBera.pValue),
        verdict(f.residualJarqueBera.pValue > 0.05, 'normal', 'not normal')],
    ], 'Tests of the residuals'),
    ...[maRootWarning(f, report)].filter(Boolean),
  );

  // Filter.
  const dt = 1 / s.rate;
  // A filter that could not run keeps its place in every legend and table, said.
  const failed = report.filters.filter((f) => f.note);
  const lines = [{ name: 'signal', x: plots.signal.index.map((i) => (i + s.difference) * dt), y: plots.signal.value },
    ...plots.filters.filter((p) => p.value.length > 0)
      .map((p) => ({ name: p.method, x: p.index.map((i) => (i + s.difference) * dt), y: p.value })),
    ...failed.map((f) => ({ name: `${f.method}: did not run`, x: [], y: [] }))];
  draw('filter-plot', plotLines(lines, { width, height: 320, xLabel: 't (s)', yLabel: `${unit} (differenced)` }),
    'The prepared signal and the filter outputs (min and max per pixel column)',
    `The prepared signal and the filter outputs over ${formatNumber(report.raw.n * dt)} s; `
    + `variance (${unit})²: ${report.table1.map((r) => `${r.signal} ${formatNumber(r.variance)}`).join(', ')}.`);
  const notes = failed.map((x) => element('li', {}, `${x.method} did not run: ${x.note}`, ...filterAdvice(x.note)));
  if (!f.converged) {
    notes.unshift(element('li', { class: 'warn' }, `The filters ran on the fitted ARMA(${f.p}, ${f.q}), which ${modelProblem(f, true)}: `
      + 'their outputs and Tables 1 and 2 rest on it. Exact maximum likelihood, or another order, may give a usable model.'));
  }
  const fm = report.filterModel;
  const same = (a, b) => a.length === b.length && a.every((v, i) => v === b[i]);
  const refitted = fm && !(same(fm.ar, f.ar) && same(fm.ma, f.ma) && fm.sigma2 === f.sigma2)
    ? ` The filters ran on the model re-estimated with R on all ${report.prepared.n} values, not on the fit above: `
      + `${[...fm.ar.map((v, i) => `φ${sub(i + 1)} = ${formatNumber(v)}`), ...fm.ma.map((v, i) => `θ${sub(i + 1)} = ${formatNumber(v)}`),
        `σ² = ${formatNumber(fm.sigma2)}`].join(', ')}.`
    : '';
  const source = { given: 'given', paper: `from eq. (27) with r = ${s.rFraction ?? 0.1}`,
    mle: 'by maximum likelihood (φ, θ held)', 'mle-joint': 'by maximum likelihood with φ, θ and σ²' }[report.rSource] ?? '';
  const repairs = report.filters.find((x) => x.repairs)?.repairs;
  const adaptiveDc = report.filters.find((x) => x.repairs)?.dcGain;
  const acted = repairs && (s.guard ?? 'floor') === 'floor'
    ? ` The adaptive filter's safeguard acted: P(k|k-1) floored at ${repairs.pFloored} steps, past S floored ${repairs.sFloored} times, `
      + `the loop shrunk at ${repairs.loopShrunk} steps`
      + (repairs.dcHeld ? `, at ${repairs.dcHeld} of them to hold its DC gain in [0, 1], where the optimal filter's lies` : '')
      + ` (Q̂ clipped to PSD at ${repairs.qClipped}).`
      + (repairs.dcHeld && adaptiveDc != null && adaptiveDc < 0.5
        ? ` Held so, its loop passes little of the signal's slow part (mean DC gain ${formatNumber(adaptiveDc)}): its long-τ Allan deviation, `
          + 'and any B or K of it in Table 2, read low for that reason, not as better filtering than the exact filter\'s.' : '')
      + (2 * Math.max(repairs.pFloored, repairs.loopShrunk) > report.prepared.n
        ? ' It acted at most steps: this output is the guarded filter\'s, not that of the paper\'s rules alone.' : '')
    : '';
  // A filter that ran but whose output is not an estimate (the core's warning: an integrator's
  // slow level, or a loop DC gain outside [0, 1]) is said first, and its rows in Tables 1 and 2
  // are struck through with the reason.
  const untrusted = report.filters.filter((x) => x.warning);
  $('filter-body').replaceChildren(
    element('p', { class: 'meta' }, `Measurement-noise variance R = ${formatNumber(report.r)} (${unit})², ${source}`
      + `; adaptive ρ = ${s.rho}.${refitted}${acted}`),
    ...untrusted.map((x) => element('p', { class: 'warning' }, `The ${x.method} filter's output is ${x.warning}. `
      + 'Its rows in Table 1 and Table 2 are struck through: they are not results.')),
    tableOf(['Table 1', 'mean', 'variance (n − 1)'], (() => {
      const means = columnFormatter(report.table1.map((r) => r.mean).filter((v, i) => formatMean(v, report.table1[i].variance, String) === String(v)));
      const variances = columnFormatter(report.table1.map((r) => r.variance));
      const struck = (r, text) => (r.warning ? element('span', { class: 'rejected', title: `not to be trusted: ${r.warning}` }, text) : text);
      return [...report.table1.map((r) => [r.warning ? `${r.signal} (not to be trusted: see above)` : r.signal,
        struck(r, formatMean(r.mean, r.variance, means)), struck(r, variances(r.variance))]),
        ...failed.map((f) => [f.method, 'did not run (see below)', '—'])];
    })()),
    element('p', { class: 'meta' }, 'Table 1: “signal” is the prepared series (differenced and demeaned); each filter\'s row is its whole output, '
      + 'its start included; the variance has divisor n − 1. A filter\'s variance column is its output\'s spread, not its error: the filters\' own '
      + 'P(k|k) is the error variance only for the colored and exact filters (classic: within about 2 %; adaptive: far below its real error).'),
    element('ul', { class: 'warnings' }, ...notes),
  );

  // Allan.
  const curves = [...report.allan.map((a) => ({ name: `${a.signal}${fitMark(a.model, a.note)}`, curve: a.curve, fitted: a.model?.fitted ?? null })),
    ...failed.map((f) => ({ name: `${f.method}: did not run`, curve: { kind: 'oadev', rate: s.rate, tau: [], dev: [], count: [] } }))];
  const shown = report.allan.map((a) => a.curve);
  draw('allan-plot', plotAllan(curves, { width, height: 420, unit }),
    `${deviationName(shown)} with ${intervalsName(shown)}; dashed: the fitted model.${intervalNotes(shown)}`,
    `${deviationName(shown)} of ${curves.map((c) => c.name).join(', ')}. Fitted coefficients: `
    + `${report.allan.map((a) => `${a.signal}: ${coefficientsText(a.converted, s.sensor, a.note, a.signal === 'raw')}`).join('; ')}.`);
  renderTable2(report);

  for (const id of ['prepare', 'identify', 'estimate', 'filter', 'allan', 'share']) $(id).hidden = false;
}

/** The name of the deviation `curves` (allanDeviation results) hold, by their kind (an
 * imported report's may be any). */
function deviationName(curves) {
  const names = { oadev: 'Allan deviation', adev: 'Allan deviation (non-overlapping)', mdev: 'modified Allan deviation',
    hdev: 'Hadamard deviation', ohdev: 'Hadamard deviation', tdev: 'time deviation' };
  const kinds = [...new Set(curves.map((c) => c.kind ?? 'oadev'))];
  const name = kinds.length === 1 ? names[kinds[0]] ?? kinds[0] : 'deviation';
  return name[0].toUpperCase() + name.slice(1);
}

/** "68 % intervals" at the curves' confidence (an imported report's own), or "no intervals". */
function intervalsName(curves) {
  const levels = [...new Set(curves.map((c) => c.confidence).filter((c) => c > 0 && c < 1))];
  if (levels.length === 0) return 'no intervals';
  return `${levels.map((c) => `${Number((100 * c).toFixed(1))} %`.replace(/^68\.3 %$/, '68 %')).join(' / ')} intervals`;
}

/** Where the intervals of `curves` are not the data's own: beyond the last τ where the data
 * narrowed the noise type (fewer than 30 averages remain; alphaRange spans all five types), each
 * interval is the widest of the five noise types'; at shorter τ where the lag-1 estimate leaves
 * neighbouring types possible (alphaIdentified false, alphaRange narrower), the widest of those;
 * a point without an EDF has no interval at all, and its bare marker is not a precise value.
 * '' when none applies (or the curves predate alphaIdentified). */
function intervalNotes(curves) {
  const notes = [];
  const every = (r) => r[0] <= -2 && r[1] >= 2;
  const typed = curves.filter((c) => c.alphaIdentified?.length === c.tau.length && c.alphaIdentified.includes(false))
    .map((c) => {
      const ranges = c.alphaRange?.length === c.tau.length ? c.alphaRange : null;
      // k: how many τ lie before the tail where every type is kept.
      let k = c.alphaIdentified.lastIndexOf(true) + 1;
      if (ranges) {
        k = c.tau.length;
        while (k > 0 && !c.alphaIdentified[k - 1] && every(ranges[k - 1])) k -= 1;
      }
      const ambiguous = ranges ? c.tau.slice(0, k).filter((_, i) => !c.alphaIdentified[i]) : [];
      return { beyond: k > 0 ? c.tau[k - 1] : 0, tail: k < c.tau.length, ambiguous };
    });
  const tails = typed.filter((t) => t.tail);
  if (tails.length > 0) {
    const beyond = Math.min(...tails.map((t) => t.beyond));
    notes.push(beyond > 0
      ? ` Beyond τ = ${formatNumber(beyond)} s the record holds fewer than 30 averages and the noise type could not be identified: the intervals there take the widest of the five noise types.`
      : ' The record is too short to identify the noise type at any τ: every interval takes the widest of the five noise types.');
  }
  // The τ (of any curve) where neighbouring types were kept, each named once.
  const ambiguous = [...new Set(typed.flatMap((t) => t.ambiguous))].sort((a, b) => a - b);
  if (ambiguous.length > 0) {
    const where = ambiguous.length === 1
      ? `At τ = ${formatNumber(ambiguous[0])} s`
      : `At ${ambiguous.length} τ (${formatNumber(ambiguous[0])} s to ${formatNumber(ambiguous[ambiguous.length - 1])} s)`;
    notes.push(` ${where} the averages leave neighbouring noise types possible: the intervals there take the widest of them.`);
  }
  const bare = curves.reduce((n, c) => n + (c.edf ?? []).filter((e, i) => !(e > 0) && c.dev[i] > 0).length, 0);
  if (bare > 0 && curves.some((c) => c.confidence > 0)) {
    notes.push(` ${bare === 1 ? 'One point has' : `${bare} points have`} no interval (Greenhall's degrees of freedom do not apply there): a marker without error bars is not a precise value.`);
  }
  return notes.join('');
}

/** What is wrong with a fit that did not converge: an iterative fit's failure to converge, or
 * an estimate that is not stationary or invertible (`the estimate is …`, any method). */
/** The roots of c[0] + c[1] z + … + c[n] z^n (c[n] ≠ 0) as [re, im] pairs, by Durand–Kerner's
 * simultaneous iteration (an MA polynomial: n ≤ a few). */
function polynomialRoots(c) {
  const n = c.length - 1;
  const mul = ([a, b], [x, y]) => [a * x - b * y, a * y + b * x];
  const div = ([a, b], [x, y]) => { const d = x * x + y * y; return [(a * x + b * y) / d, (b * x - a * y) / d]; };
  // Horner on the monic polynomial.
  const value = (z) => c.slice(0, n).reduceRight((acc, k) => { const m = mul(acc, z); return [m[0] + k / c[n], m[1]]; }, [1, 0]);
  let roots = Array.from({ length: n }, (_, k) => { let z = [1, 0]; for (let j = 0; j < k; j++) z = mul(z, [0.4, 0.9]); return z; });
  for (let iteration = 0; iteration < 500; iteration++) {
    let moved = 0;
    roots = roots.map((z, i) => {
      let d = [1, 0];
      roots.forEach((w, j) => { if (j !== i) d = mul(d, [z[0] - w[0], z[1] - w[1]]); });
      const step = div(value(z), d);
      moved = Math.max(moved, Math.hypot(...step) / Math.max(1, Math.hypot(...z)));
      return [z[0] - step[0], z[1] - step[1]];
    });
    if (moved < 1e-15) break;
  }
  return roots;
}

/** How near the unit circle an MA root may lie before the page says so: 1 % of its modulus.
 * The θ's standard errors alone do not tell: they are a normal approximation, which fails at the
 * boundary, and on the difference of white noise (an MA root at 1 exactly) exact maximum
 * likelihood put θ₁ at −0.9919 … −0.9993, 2 to 8 standard errors inside, on 8 seeds of 1e4. */
const MA_ROOT_MARGIN = 0.01;

/** The MA root of `fit` nearest the unit circle, when it lies within 2 standard errors of it
 * (of the root's modulus, by the delta method with the θ's errors added in full, which no
 * correlation between them exceeds) or within MA_ROOT_MARGIN: the model is then close to
 * non-invertible. `null` otherwise. */
function nearUnitMaRoot(fit) {
  const theta = [...fit.ma];
  while (theta.length && theta[theta.length - 1] === 0) theta.pop();
  if (!theta.length || !theta.every(Number.isFinite)) return null;
  const se = theta.map((_, j) => fit.stdErrors?.[fit.ar.length + j]);
  const known = se.every((e) => Number.isFinite(e));
  const c = [1, ...theta];
  let nearest = null;
  let atOne = false;
  for (const r of polynomialRoots(c)) {
    const modulus = Math.hypot(...r);
    // |θ'(r)|: how far the root moves per unit change of a coefficient (∂r/∂θⱼ = −rʲ/θ'(r)).
    let slope = [0, 0];
    let power = [1, 0];
    for (let j = 1; j < c.length; j++) {
      slope = [slope[0] + j * c[j] * power[0], slope[1] + j * c[j] * power[1]];
      power = [power[0] * r[0] - power[1] * r[1], power[0] * r[1] + power[1] * r[0]];
    }
    const error = known ? se.reduce((sum, e, j) => sum + modulus ** (j + 1) * e, 0) / Math.hypot(...slope) : null;
    const near = Math.abs(modulus - 1) <= MA_ROOT_MARGIN || (error != null && modulus - 1 <= 2 * error);
    if (near && (nearest == null || modulus < nearest.modulus)) nearest = { root: r, modulus, error, atOne: false };
    // A root near z = 1 (what a difference leaves), which need not be the nearest (an MA(2)
    // with θ ≈ (0, −1) has roots near ±1).
    if (near && r[0] > 0 && Math.abs(r[1]) < 0.05 * modulus) atOne = true;
  }
  return nearest && { ...nearest, atOne };
}

/** The Estimate section's warning of an MA root at the unit circle (`null` when there is none):
 * what it means, and that the raw record's tests say whether the difference was needed. The
 * page says; the difference order stays as set. */
function maRootWarning(fit, report) {
  const near = nearUnitMaRoot(fit);
  if (!near) return null;
  const s = report.settings;
  const [re, im] = near.root;
  const at = Math.abs(im) < 1e-9 ? formatNumber(re) : `${formatNumber(re)} ${im < 0 ? '−' : '+'} ${formatNumber(Math.abs(im))}i`;
  const distance = near.modulus - 1;
  // Two figures: the distance and the error are judged, not read to the digit.
  const two = (v) => String(Number(v.toPrecision(2)));
  const side = `${two(Math.abs(distance))} ${distance < 0 ? 'inside' : 'outside'} the unit circle`;
  // One θ: the root's standard error follows from θ's; more: a bound (their errors added).
  const errors = near.error == null
    ? 'θ has no standard errors'
    : fit.ma.length > 1 ? `its standard error, from θ's, at most ${two(near.error)}`
      : `${two(Math.abs(distance) / near.error)} times its standard error of ${two(near.error)}`;
  const parts = [`An MA root of the fitted model, z = ${at}, lies ${side} (${errors}): the model is close to non-invertible, `
    + 'and standard errors, a normal approximation, do not hold this near the boundary.'];
  // The factor (1 − z) that a difference of a stationary record leaves in its MA part.
  if (s.difference > 0 && near.atOne) {
    const raw = report.tests?.raw;
    const over = 'A root at z ≈ 1 is what differencing a record that is stationary already leaves (over-differencing)';
    if (!raw) parts.push(`${over}: the difference may not have been needed. Tests of the raw record would say whether it is stationary (this report was saved without them).`);
    else if (raw.adf.pValue < 0.05) parts.push(`${over}: the difference may not have been needed. The raw record's tests (Prepare) say whether it is stationary: ${rawTestsSaid(raw)}.`);
    else parts.push(`${over}; here the raw record's tests (Prepare) find a unit root: ${rawTestsSaid(raw)}.`);
  }
  const fm = report.filterModel;
  const sameMa = !fm || (fm.ma.length === fit.ma.length && fm.ma.every((v, i) => v === fit.ma[i]));
  parts.push(sameMa ? 'The filters below run on this model, near non-invertibility.'
    : 'The filters below run on the model re-estimated with R (see there), not on this one.');
  if (s.difference > 0) parts.push(`The paper differences once; the difference order (${s.difference}) is a setting, kept as chosen.`);
  return element('ul', { class: 'warnings' }, element('li', { class: 'warn', 'data-warning': 'ma-unit-root' }, parts.join(' ')));
}

/** The raw record's ADF and KPSS in words, and what they conclude together. */
function rawTestsSaid(raw) {
  const unitRoot = raw.adf.pValue >= 0.05;
  const stationary = raw.kpss.pValue > 0.05;
  const tests = `ADF ${unitRoot ? 'does not reject' : 'rejects'} a unit root (p ${formatTestP(raw.adf)}), `
    + `KPSS ${stationary ? 'does not reject' : 'rejects'} stationarity (p ${formatTestP(raw.kpss)})`;
  if (!unitRoot && stationary) return `${tests}: by both it is stationary already`;
  if (unitRoot && !stationary) return `${tests}: by both it is not stationary, and the difference is needed`;
  if (!unitRoot) return `${tests}: it is neither a random walk nor stationary about one level (slow terms, a bias instability or a drift, move it), and the two do not settle it`;
  return `${tests}: neither rejects its null, and the two do not settle it`;
}

/** What the raw record's ADF and KPSS say of the difference (`raw` absent: a report saved
 * before they were run). The page says; the difference order stays the user's setting. */
function rawRecordVerdict(raw, difference) {
  if (!raw) return 'This report was saved before the raw record was tested: it does not say whether the difference was needed.';
  const made = difference === 1 ? 'the difference' : `the ${difference} differences`;
  const overDifferenced = raw.adf.pValue < 0.05 && raw.kpss.pValue > 0.05;
  return `Whether ${made} was needed: on the raw record ${rawTestsSaid(raw)}.`
    + (overDifferenced ? ` A stationary record differenced is over-differenced: an MA root at the unit circle (see the model below).` : '')
    + (raw.adf.pValue < 0.05 ? ' The paper differences once; the difference order is a setting.' : '');
}

function modelProblem(fit, asVerb = false) {
  const message = fit.message ?? '';
  if (/^the estimate is /.test(message)) return asVerb ? message.replace(/^the estimate /, '') : message;
  return `did not converge${message ? `: ${message}` : ''}`;
}

// ---- the noise models of every axis --------------------------------------------------------

/** The three terms a navigation filter takes, per sensor: key, symbol, name. */
const FILTER_TERMS = {
  gyro: [['angleRandomWalk', 'N', 'Angle random walk'], ['biasInstability', 'B', 'Bias instability'], ['rateRandomWalk', 'K', 'Rate random walk']],
  accel: [['angleRandomWalk', 'N', 'Velocity random walk'], ['biasInstability', 'B', 'Bias instability'], ['rateRandomWalk', 'K', 'Acceleration random walk']],
};

/** The noise models of every axis: one Allan chart per sensor and unit (x, y, z overlaid with
 * their fitted models, as the ROS tools plot them), and a table per sensor with a summary row
 * (the largest, as Kalibr users take it, and the mean). */
function renderNoise(noise, axes, used, rate) {
  noiseShown = { noise, axes, used, rate, gmwm: null };
  resetGmwm();
  const groups = new Map();
  for (const a of axes) {
    const key = `${a.role} ${rateUnitOf(a.role, a.unit)}`; // increments were analysed as rates
    if (!groups.has(key)) groups.set(key, []);
    groups.get(key).push(a);
  }
  const figures = [...groups.keys()].map((_, k) => element('figure', { id: `noise-plot-${k}` }));
  const tables = [];
  // Each chart is drawn at the width its grid cell shows it: gyros and accelerometers sit side
  // by side, and a chart drawn at the page's width was shown at about half scale (its 12 px
  // text at 6 px). The cells are laid out first, with the section shown.
  $('noise-charts').replaceChildren(...figures);
  $('noise').hidden = false;
  for (const [k, [key, members]] of [...groups].entries()) {
    const [role, unit] = key.split(' ');
    const id = `noise-plot-${k}`;
    const shownWidth = Math.floor(figures[k].getBoundingClientRect().width) || document.querySelector('main').clientWidth - 8;
    const width = Math.min(1100, Math.max(320, shownWidth));
    const curves = members.map((a) => ({ name: `${a.label}${fitMark(noise[a.label].model, noise[a.label].note)}`, curve: noise[a.label].curve, fitted: noise[a.label].model?.fitted ?? null }));
    const sensor = role === 'accel' ? 'Accelerometers' : 'Gyros';
    const shown = curves.map((c) => c.curve);
    draw(id, plotAllan(curves, { width, height: 420, unit: UNIT_TEXT[unit] ?? unit }),
      `${sensor} (${UNIT_TEXT[unit] ?? unit}): ${deviationName(shown)} of ${members.map((a) => a.label).join(', ')} with ${intervalsName(shown)}; dashed: each fitted model.${intervalNotes(shown)}`,
      `${sensor}, ${deviationName(shown)} in ${UNIT_TEXT[unit] ?? unit}. Fitted coefficients: `
      + `${members.map((a) => `${a.label}: ${coefficientsText(noise[a.label].converted, role, noise[a.label].note)}`).join('; ')}.`);
    tables.push(noiseTable(role, members, noise));
  }
  const lattices = axes.map((a) => latticeLine(a, noise[a.label].lattice)).filter(Boolean);
  $('noise-body').replaceChildren(element('ul', { class: 'used' }, ...[...used, ...lattices].map((line) => element('li', {}, line))), ...tables);
  $('noise').hidden = false;
  for (const button of CONFIG_BUTTONS) button.disabled = false;
}

/** The per-axis table of one sensor, with its summary rows. */
function noiseTable(role, members, noise) {
  // The three terms filters take, and Q and R beside them when an axis's fit has them (a fit
  // with a ramp but no K must not read as a sensor with neither).
  const names = TERM_NAMES[role] ?? TERM_NAMES.gyro;
  const has = (key) => members.some((a) => noise[a.label].converted?.[key] != null);
  const terms = [...(has('quantization') ? [['quantization', 'Q', names[0]]] : []), ...(FILTER_TERMS[role] ?? FILTER_TERMS.gyro),
    ...(has('rateRamp') ? [['rateRamp', 'R', names[4]]] : [])];
  const cells = members.map((a) => terms.map(([key]) => noise[a.label].converted?.[key] ?? null));
  const unitOf = (j) => cells.map((row) => row[j]?.unit).find(Boolean);
  const header = [role === 'accel' ? 'Accelerometer axis' : 'Gyro axis',
    ...terms.map(([, symbol, name], j) => `${name} (${symbol})${unitOf(j) ? `, ${unitOf(j)}` : ''}`), 'Fit (χ² test)'];
  const notations = terms.map((_, j) => columnNotation(cells.flatMap((row) => (row[j] ? [row[j].value, row[j].low, row[j].high] : []))));
  const rows = members.map((a, i) => {
    const rejected = fitRejected(noise[a.label].model);
    return [a.label, ...cells[i].map((c, j) => {
      if (!c) return noise[a.label].note ? 'no fit' : '—';
      // Beside B, the floor datasheets quote (0.664·B) and the τ where it sits.
      const floor = terms[j][0] === 'biasInstability' ? biasFloor(noise[a.label]) : null;
      const shown = formatMeasured(c.value, c.low, c.high, formatNumber, notations[j]);
      const floorText = floor && formatMeasured(floor.factor * c.value, floor.factor * c.low, floor.factor * c.high, formatNumber, notations[j]).value;
      // The fitted curve's minimum in the table's unit (B has the unit of the deviation).
      const minimumText = floor && formatNumber(Number((floor.minimum * (c.value / noise[a.label].model.biasInstability.value)).toPrecision(3)));
      return element('span', rejected ? { class: 'rejected' } : {}, shown.value, element('br', {}),
        element('small', { class: 'interval' }, `${shown.low} … ${shown.high}`),
        ...(floor ? [element('br', {}), element('small', { class: 'floor' },
          `0.664·B = ${floorText} (B alone)`), element('br', {}), element('small', { class: 'floor' },
          `fitted minimum ${minimumText} at ${floor.where}`),
        ...(floor.note ? [element('br', {}), element('small', { class: 'floor' }, floor.note)] : [])] : []));
    }), verdictCell(noise[a.label].model)];
  });
  if (members.length > 1) {
    const sums = terms.map((_, j) => summaryRows(cells.map((row) => row[j]?.value)));
    // The summary rows to the digits of the column: the largest as its own axis writes it, the
    // mean to the digit of the narrowest interval of the column.
    // A summary taken from a rejected fit (for the largest, an axis at that value; for the
    // mean, any axis in it) is struck through as that axis is: the configs write it.
    const rejectedAxis = members.map((a) => fitRejected(noise[a.label].model));
    const summary = (j, v, which) => {
      if (v == null) return '—';
      const column = cells.map((row, i) => ({ cell: row[j], rejected: rejectedAxis[i], label: members[i].label })).filter((c) => c.cell);
      const own = which === 'largest' ? column.find((c) => c.cell.value === v) : null;
      const width = own ? own.cell.high - own.cell.low : Math.min(...column.map((c) => c.cell.high - c.cell.low));
      const text = formatMeasured(v, own ? own.cell.low : v - width / 2, own ? own.cell.high : v + width / 2, formatNumber, notations[j]).value;
      // The axes the value comes from: every axis at the largest (ties), every finite one for the mean.
      const from = column.filter((c) => (which === 'largest' ? c.cell.value === v : Number.isFinite(c.cell.value)));
      const rejected = from.some((c) => c.rejected);
      // Of fewer axes than the table has: said (an axis whose data do not show the term is not
      // in it, and one without a fit neither).
      // The largest names its axis (a row of largest values mixes axes); the mean says when it
      // is of fewer axes than the table has.
      const partial = which === 'largest' && members.length > 1
        ? [element('br', {}), element('small', { class: 'axes-note' }, from.map((c) => c.label).join(', '))]
        : which === 'mean' && from.length < members.length
          ? [element('br', {}), element('small', { class: 'axes-note' }, `of ${from.length} of ${members.length} axes`)] : [];
      return element('span', rejected ? { class: 'rejected', title: 'taken from a fit its test rejects' } : {}, text, ...partial);
    };
    // The configs take this row with IEEE 952 chosen (with GMWM, each axis's GMWM fit instead).
    const unfitted = members.filter((a) => !noise[a.label].model).map((a) => a.label);
    const excludes = unfitted.length > 0 ? `; excludes ${unfitted.join(', ')}: no fit` : '';
    rows.push([element('span', {}, 'largest', element('br', {}), element('small', {}, `the IEEE 952 configs use it${excludes}`)),
      ...sums.map((x, j) => summary(j, x.largest, 'largest'))]);
    rows.push(['mean', ...sums.map((x, j) => summary(j, x.mean, 'mean'))]);
  }
  const notes = members.filter((a) => noise[a.label].note).map((a) => element('li', {}, `${a.label}: ${noise[a.label].note}`));
  const unwritten = terms.filter(([key]) => key === 'quantization' || key === 'rateRamp').map(([, symbol]) => symbol);
  if (unwritten.length > 0) {
    notes.push(element('li', {}, `${unwritten.join(' and ')}: in the fit of an axis, shown here; the filter configs have no key for ${unwritten.length > 1 ? 'them' : 'it'}, and do not write ${unwritten.length > 1 ? 'them' : 'it'}.`));
  }
  const rejectedLabels = members.filter((a) => fitRejected(noise[a.label].model)).map((a) => a.label);
  if (members.length > 1 && rejectedLabels.length > 0) {
    notes.push(element('li', {}, `The summary rows are struck through where they come from a rejected fit (${rejectedLabels.join(', ')}): the filter configs written from them say so in a WARNING line.`));
  }
  for (const a of members) {
    if (fitRejected(noise[a.label].model)) {
      const leftOut = leftOutText(noise[a.label].model, role);
      notes.push(element('li', {}, `${a.label}: the model does not fit the measured Allan deviation (rejected at 1 %): its coefficients are struck through and are not to be trusted as they stand. ${leftOut ? `${leftOut} ` : ''}${leftOut ? 'Otherwise, the' : 'The'} curve may hold a term the IEEE 952 model lacks (a Gauss–Markov bias, say), outliers or a temperature drift: the GMWM noise model below has terms for a Gauss–Markov bias, and a robust fit for outliers.`));
    }
    for (const line of noise[a.label].model?.notes ?? []) notes.push(element('li', {}, `${a.label}: ${line}`));
    const lattice = noise[a.label].lattice;
    if (lattice && lattice.noiseSteps < 1) {
      notes.push(element('li', {}, `${a.label}: the noise at τ₀ is ${lattice.noiseSteps.toPrecision(2)} of the samples' step (${formatNumber(Number(lattice.step.toPrecision(6)))} ${axisUnitText(a)}): under one step the rounding is not white noise but follows the signal, so the Allan deviation at short τ is biased (σ 0.01 under a step of 0.05 reads 40 % low) and Q and N are not the sensor's noise. A finer resolution (or a dithered output) is needed to measure them.`));
    }
  }
  return element('div', {}, tableOf(header, rows, `${role === 'accel' ? 'Accelerometer' : 'Gyro'} noise coefficients`), element('ul', { class: 'warnings' }, ...notes));
}

/** What a chart's legend says beside a curve whose fit was rejected or could not run. */
function fitMark(model, note) {
  if (fitRejected(model)) return ' (fit rejected)';
  return !model && note ? ' (no fit)' : '';
}

/** What a rejected fit says first: the terms it left out near the three standard errors
 * needed (two or more), which may be what it misses, with the verdict of the fit that kept
 * each; '' when there are none. */
function leftOutText(model, sensor) {
  const names = TERM_NAMES[sensor] ?? TERM_NAMES.gyro;
  const suspects = (model?.dropped ?? []).filter((d) => d.z >= 2);
  if (suspects.length === 0) return '';
  const described = suspects.map((d) => {
    const j = TERMS.findIndex(([key]) => key === d.term);
    const kept = d.gof ? (d.gof.pValue >= 0.01 ? `; with it kept, the fit passes: p = ${d.gof.pValue.toPrecision(2)}` : '; with it kept, the fit is rejected too') : '';
    return `${names[j].toLowerCase()} ${TERMS[j][1]} (${d.z.toFixed(1)} standard errors${kept})`;
  });
  // A term whose fit passes is kept by the fit itself (its verdict needs it); a report saved
  // before that rule may still hold one.
  const curable = suspects.some((d) => d.gof && d.gof.pValue >= 0.01);
  return `The fit left out ${described.join(' and ')}, under the 3 standard errors it needs to show a term: ${curable
    ? `the misfit may be ${suspects.length > 1 ? 'those terms' : 'that term'}, too weak in this record to be shown (a longer record would tell).`
    : `kept, ${suspects.length > 1 ? 'they do' : 'it does'} not make the model fit either.`}`;
}

/** The lattice an axis's samples sit on, as a used line: its step, and the share of the Allan
 * variance at τ₀ its rounding (white noise of q²/12) makes; null when the samples are on no
 * lattice or its rounding is under 0.1 % of it (values printed to a few decimals). */
function latticeLine(a, lattice) {
  if (!lattice || (lattice.noiseSteps >= 1 && lattice.share < 1e-3)) return null;
  const step = `${formatNumber(Number(lattice.step.toPrecision(6)))} ${axisUnitText(a)}`;
  const said = lattice.noiseSteps >= 1
    ? `its rounding, white noise of q²/12, is ${(100 * lattice.share).toPrecision(2)} % of the Allan variance at τ₀ and is counted in N`
    : `the noise at τ₀ is under one step (${lattice.noiseSteps.toPrecision(2)}): see the warning below the table`;
  return `“${a.label}”: samples on steps of q = ${step} (detected: every difference a whole number of steps; the noise at τ₀ is ${lattice.noiseSteps.toPrecision(3)} steps); ${said}`;
}

/** Whether a fit's goodness-of-fit test rejects it at 1 %. */
function fitRejected(model) {
  return model?.gof != null && model.gof.pValue < 0.01;
}

/** The verdict of a fit: its χ² statistic, df and p-value, and what that means. */
function verdictCell(model) {
  if (!model) return '—';
  if (!model.gof) return 'no test (too few τ)';
  const { statistic, df, pValue } = model.gof;
  const said = fitRejected(model) ? 'rejected at 1 %' : 'fits';
  // A test statistic and its p-value to three and two digits: more would be noise.
  // A p-value that underflowed to 0 is below the smallest number the test can write.
  const p = pValue === 0 ? '< 1e-300' : pValue < 1e-3 ? pValue.toExponential(1) : String(Number(pValue.toPrecision(2)));
  return element('span', { class: fitRejected(model) ? 'verdict rejected' : 'verdict' }, said, element('br', {}),
    element('small', {}, `χ² ${Number(statistic.toPrecision(3))}, df ${df}, p ${p}`));
}

/** The noise models shown, for the config exports: { noise, axes, used, rate, plan, settings,
 * gmwm: null (IEEE 952) or { choice, robust, fits: label → { fit, wavelet } | { error } } }. */
let noiseShown = null;

// ---- the GMWM noise model -------------------------------------------------------------------

const GMWM_TERM_IDS = ['gm-qn', 'gm-wn', 'gm-rw', 'gm-dr'];

/** The model the form asks for: null (IEEE 952), 'auto', or the terms ticked. */
function gmwmChoice() {
  const kind = $('s-model').value;
  if (kind === 'ieee') return null;
  if (kind === 'auto') return 'auto';
  const terms = GMWM_TERM_IDS.filter((id) => $(id).checked).map((id) => $(id).value);
  for (let k = 0; k < Number($('gm-count').value); k++) terms.push('GM');
  return terms;
}

/** The name of a fit, as the page and the config files say it. */
function fitName(gmwm) {
  if (!gmwm) return 'IEEE 952 (fitNoiseModel, the Allan deviation fit)';
  const how = gmwm.choice === 'auto' ? 'terms chosen by WVIC' : `terms ${gmwm.choice.join(' + ')}`;
  return `GMWM (fitGmwm, ${how}${gmwm.robust ? ', robust' : ''})`;
}

/** Back to the IEEE 952 model: the GMWM fits are dropped and the config files use IEEE 952. */
function resetGmwm() {
  if (noiseShown) {
    noiseShown.gmwm = null;
    linkGmwm(noiseShown);
  }
  $('gmwm-out').hidden = true;
  $('gmwm-charts').replaceChildren();
  $('gmwm-body').replaceChildren();
  delete document.body.dataset.gmwm;
  const asked = $('s-model').value !== 'ieee';
  $('gmwm-status').textContent = asked
    ? 'Press “Fit the model”: until then the config files are written from the IEEE 952 fit.'
    : 'The config files are written from the IEEE 952 fit.';
}

/** Fits the GMWM model the form asks for on every axis (each on the worker that holds it). */
async function fitGmwmAll() {
  const choice = gmwmChoice();
  if (!noiseShown?.plan || !choice) return;
  if (Array.isArray(choice) && choice.length === 0) {
    $('gmwm-status').textContent = 'Tick at least one term (or choose “terms chosen by WVIC”).';
    return;
  }
  const shownNow = noiseShown;
  const { axes, plan, settings } = shownNow;
  if (plan.some(({ computer }) => computer.replaced)) {
    $('gmwm-status').textContent = `No GMWM fit: ${REPLACED}.`;
    return;
  }
  const robust = $('s-gmwm-robust').checked;
  const gen = generation;
  const fits = {};
  $('fit-gmwm').disabled = true;
  document.body.dataset.gmwm = 'working';
  $('gmwm-status').textContent = `Fitting the GMWM model on ${axes.length} ${axes.length > 1 ? 'axes' : 'axis'}…`;
  try {
    await Promise.all(plan.map(async ({ computer, mine }) => {
      for (const axis of mine) {
        try {
          fits[axis.label] = await computer.call('gmwm', { index: axis.index, settings: axisSettings(settings, axis), model: choice, robust });
        } catch (error) {
          if (isFatal(error) || error.message === 'cancelled') throw error;
          fits[axis.label] = { error: error.message };
        }
      }
    }));
  } catch (error) {
    // A newer request took the page; if these results are still shown, so is the fit's state.
    if (gen !== generation || noiseShown !== shownNow) {
      if (noiseShown === shownNow) resetGmwm();
      return;
    }
    const restarted = isFatal(error) ? await recoverWorker() : '';
    resetGmwm();
    $('gmwm-status').textContent = withNote(`The GMWM fit stopped: ${error.message}`, restarted);
    return;
  } finally {
    $('fit-gmwm').disabled = !noiseShown?.plan;
  }
  if (gen !== generation || noiseShown !== shownNow) {
    if (noiseShown === shownNow) resetGmwm();
    return;
  }
  shownNow.gmwm = { choice, robust, fits, axes };
  try {
    renderGmwm();
  } catch (error) {
    resetGmwm();
    $('gmwm-status').textContent = `The GMWM fit could not be shown: ${error.message}`;
    return;
  }
  document.body.dataset.gmwm = 'done';
  linkGmwm(shownNow);
}

/** The GMWM model a link records: the choice of terms and the robust option (the link is
 * opened with the record, and fits it again). */
function linkedGmwmOf(gmwm) {
  return { choice: gmwm.choice, robust: gmwm.robust };
}

/** The link (and the report's settings) of the analysis shown take the GMWM model fitted on its
 * noise models, or drop it when that fit goes: opened, the link fits the same model again. */
function linkGmwm(of) {
  const settings = window.gyrokit.settings;
  if (!settings || !shown || shown.saved || !of || of.settings !== shown.settings) return;
  const { gmwm: _dropped, ...rest } = settings;
  const next = of.gmwm ? { ...rest, gmwm: linkedGmwmOf(of.gmwm) } : rest;
  if (JSON.stringify(next) === JSON.stringify(settings)) return;
  window.gyrokit.settings = next;
  updateShareLink(next);
}

/** A link's GMWM model, fitted again on the noise models just shown (the form set to it); one
 * this page cannot fit is said so, and the configs stay with IEEE 952. */
function fitLinkedGmwm(gmwm) {
  const terms = Object.keys(GMWM_VALUES);
  const choice = gmwm?.choice;
  const valid = isPlain(gmwm) && typeof gmwm.robust === 'boolean'
    && (choice === 'auto' || (Array.isArray(choice) && choice.length > 0 && choice.every((t) => terms.includes(t))));
  if (!valid) {
    $('gmwm-status').textContent = `The ${pendingFrom}'s GMWM model, ${JSON.stringify(gmwm)}, is not one this page fits `
      + `(choice 'auto' or terms of ${terms.join(', ')}, robust true or false): it was not fitted, and the config files are written from the IEEE 952 fit.`;
    return;
  }
  setGmwmForm(gmwm);
  showStatus(`Fitting the ${pendingFrom}'s GMWM model (${fitName(gmwm)})…`);
  return fitGmwmAll();
}

/** The GMWM form set to a model, without its change events (which would drop a fit shown). */
function setGmwmForm({ choice, robust }) {
  $('s-model').value = choice === 'auto' ? 'auto' : 'terms';
  $('gmwm-terms').hidden = choice === 'auto';
  if (choice !== 'auto') {
    for (const id of GMWM_TERM_IDS) $(id).checked = choice.includes($(id).value);
    $('gm-count').value = String(choice.filter((t) => t === 'GM').length);
  }
  $('s-gmwm-robust').checked = robust;
}

/** The GMWM part: the chart of the axis chosen, a table of every axis, the verdicts. */
function renderGmwm() {
  const { gmwm } = noiseShown;
  const { axes } = gmwm;
  const labels = axes.map((a) => a.label);
  const select = $('s-gmwm-axis');
  const keep = select.value;
  select.replaceChildren(...labels.map((c) => element('option', { value: c }, c)));
  select.value = labels.includes(keep) ? keep : labels[0];
  select.parentElement.hidden = labels.length < 2;
  drawGmwm(select.value);
  const failed = axes.filter((a) => gmwm.fits[a.label]?.error);
  const rejected = axes.filter((a) => fitRejected(gmwm.fits[a.label]?.fit));
  const byRole = new Map();
  for (const a of axes) {
    if (!byRole.has(a.role)) byRole.set(a.role, []);
    byRole.get(a.role).push(a);
  }
  const tables = [...byRole].map(([role, members]) => gmwmTable(role, members, gmwm));
  const level = axes.map((a) => gmwm.fits[a.label]?.fit?.confidence).find((c) => Number.isFinite(c));
  const notes = [
    ...(level ? [`The intervals below are at ${Math.round(100 * level)} % (the IEEE 952 table's above at ${Math.round(100 * (noiseShown?.axes?.map((a) => noiseShown.noise[a.label]?.model?.confidence).find(Number.isFinite) ?? 0.683))} %).`] : []),
    ...failed.map((a) => `${a.label}: no GMWM fit (${gmwm.fits[a.label].error}); the config files leave it out and name it in a WARNING line: fit other terms, or choose IEEE 952.`),
    ...rejected.map((a) => `${a.label}: the GMWM model is rejected by its χ² test at 1 %: its values are struck through and are not to be trusted as they stand. `
      + (gmwm.choice === 'auto'
        ? `It is the best of the 63 candidate sums, so none fits: the record holds something these terms do not describe (a sensor's internal filter, quantization steps, a temperature drift).${gmwm.robust ? ' The robust fit, which takes outliers out, does not fit either.' : ' Tick the robust fit if it has outliers.'}`
        : `Try other terms (“terms chosen by WVIC”, more GM terms)${gmwm.robust ? '' : ', or the robust fit if the record has outliers'}.`)),
  ];
  $('gmwm-body').replaceChildren(...tables, element('ul', { class: 'warnings' }, ...notes.map((n) => element('li', {}, n))),
    ...(gmwm.choice === 'auto' ? [supportedList(axes, gmwm)] : []));
  $('gmwm-out').hidden = false;
  const state = failed.length > 0 || rejected.length > 0 ? ' (see the warnings below the table)' : '';
  $('gmwm-status').textContent = `Shown: ${fitName(gmwm)} on ${axes.length} ${axes.length > 1 ? 'axes' : 'axis'}${state}. The config files are written from it.`;
}

/** The unit of an axis' samples as the page writes it (increments were analysed as rates). */
function axisUnitText(a) {
  const u = rateUnitOf(a.role, a.unit);
  return UNIT_TEXT[u] ?? u ?? 'u';
}

/** The chart of one axis: the measured wavelet variance with its intervals and the implied
 * curve (dashed), and each term's own curve (dashed, no markers). */
function drawGmwm(label) {
  const { gmwm } = noiseShown;
  const { axes } = gmwm;
  const axis = axes.find((a) => a.label === label);
  const entry = gmwm.fits[label];
  const id = 'gmwm-plot';
  const figure = element('figure', { id });
  $('gmwm-charts').replaceChildren(figure);
  if (!entry?.fit) {
    figure.append(element('p', { class: 'meta' }, `${label}: no GMWM fit (${entry?.error ?? 'not fitted'}).`));
    return;
  }
  const { fit, wavelet } = entry;
  if (!wavelet) {
    figure.append(element('p', { class: 'meta' }, `${label}: GMWM model ${fit.model.join(' + ')}, from the saved report. `
      + 'Its chart is not drawn: the report does not hold the measured wavelet variance (a report saved before it did). The table and the config files are the report\'s fit.'));
    return;
  }
  const u = axisUnitText(axis);
  const width = Math.min(1100, Math.max(320, document.querySelector('main').clientWidth - 8));
  // plotAllan draws any curve in the shape of an Allan result (its kind and counts unused here).
  const curve = (tau, dev, low = [], high = []) => ({ kind: 'oadev', rate: noiseShown.rate, tau, dev, count: tau.map(() => 0), low, high });
  const lines = [
    { name: `${label}: measured (95 %)${fitRejected(fit) ? ', fit rejected' : ''}`, curve: curve(wavelet.tau, wavelet.wv, wavelet.low, wavelet.high), fitted: fit.implied.wv },
    ...fit.terms.map((t, k) => ({ name: termLabel(t, k, fit.terms), curve: curve(fit.implied.tau, t.wv), dashed: true })),
  ];
  const verdict = fitRejected(fit) ? 'rejected by its χ² test at 1 %' : 'not rejected by its χ² test';
  // The alt text states the values (a screen reader cannot read the curves).
  const units = gmwmDisplayUnits(axis);
  const values = fit.terms.flatMap((t) => GMWM_VALUES[t.type].filter(([key]) => t[key] != null && !(t.atBound && key === 'tauC'))
    .map(([key, symbol, unit]) => {
      const v = gmwmShown(t, key, unit, u, units);
      return `${symbol} ${formatMeasured(v.value, v.low, v.high, formatNumber).value} ${v.unit}`;
    }));
  if (fit.whiteNoise) {
    const w = fit.whiteNoise;
    const v = gmwmShown({ angleRandomWalk: w.value, low: { angleRandomWalk: w.low }, high: { angleRandomWalk: w.high } }, 'angleRandomWalk', GMWM_VALUES.WN[0][2], u, units);
    values.push(`white part (with the GM under one sample) N ${formatMeasured(v.value, v.low, v.high, formatNumber).value} ${v.unit}`);
  }
  draw(id, plotAllan(lines, { width, height: 420, unit: u, yLabel: `wavelet variance (${u})²` }),
    `${label}: Haar wavelet variance with 95 % intervals, the GMWM model ${fit.model.join(' + ')} (dashed, the first curve's colour; ${verdict}) and each term's own curve (dashed)`,
    `${label}: GMWM model ${fit.model.join(' + ')}, ${verdict}: ${values.join(', ')}`);
}

/** A term's legend text: its type, numbered when several GMs. */
function termLabel(t, k, terms) {
  if (t.type !== 'GM') return t.type;
  const gms = terms.filter((x) => x.type === 'GM');
  return gms.length > 1 ? `GM ${gms.indexOf(t) + 1}` : 'GM';
}

/** u·s and u·√s as engineers write them: rad/s·√s is rad/√s, m/s²·√s is m/s/√s. */
function timesSeconds(u, half) {
  const per = u.endsWith('/s') ? u.slice(0, -2) : u.endsWith('/s²') ? u.slice(0, -1) : null;
  if (per == null) return half ? `${u}·√s` : `${u}·s`;
  return half ? `${per}/√s` : per;
}

/** The values of one term, with intervals, in the axis unit u. */
const GMWM_VALUES = {
  QN: [['quantization', 'Q', (u) => timesSeconds(u, false)]],
  WN: [['angleRandomWalk', 'N', (u) => timesSeconds(u, true)]],
  RW: [['rateRandomWalk', 'K', (u) => `${u}/√s`]],
  DR: [['rateRamp', 'R', (u) => `${u}/s`]],
  GM: [['sigmaB', 'σ_b', (u) => u], ['tauC', 'τc', () => 's']],
};

/** The scales and units that take a GMWM value in the axis unit u to the units of the IEEE 952
 * table above it (σ_b takes B's, τc stays in s): both tables then read the same quantity alike
 * (N = 0.0439 °/√s beside 2.28 °/√h read as two sensors). Every conversion is a scale, so a
 * model of ones converted gives them. `null`: the axis's unit has no conversion. */
function gmwmDisplayUnits(a) {
  const ones = Object.fromEntries(TERMS.map(([key]) => [key, { value: 1, low: 1, high: 1 }]));
  const options = a.role === 'accel' ? { sensor: 'accel', accelUnit: rateUnitOf(a.role, a.unit) } : { rateUnit: rateUnitOf(a.role, a.unit) };
  try {
    const c = convertNoiseModel({ ...ones, method: 'weighted', confidence: 0.5, fitted: [], notes: [], dropped: [] }, options);
    const scale = ({ value, unit }) => ({ factor: value, unit });
    return { quantization: scale(c.quantization), angleRandomWalk: scale(c.angleRandomWalk), sigmaB: scale(c.biasInstability),
      rateRandomWalk: scale(c.rateRandomWalk), rateRamp: scale(c.rateRamp), tauC: { factor: 1, unit: 's' } };
  } catch {
    return null;
  }
}

/** A GMWM term's value, interval and unit, in the IEEE 952 table's units when the axis's unit
 * has them (otherwise in u, as fitted). */
function gmwmShown(t, key, unit, u, units) {
  const to = units?.[key];
  const scaled = (v) => (to && Number.isFinite(v) ? v * to.factor : v);
  return { value: scaled(t[key]), low: scaled(t.low[key]), high: scaled(t.high[key]), unit: to ? to.unit : unit(u) };
}

/** The table of one sensor's axes: a column per term type, the verdict last. */
function gmwmTable(role, members, gmwm) {
  // WN's column also holds the white part of a GM faster than one sample (whiteNoise).
  const kinds = ['QN', 'WN', 'RW', 'DR', 'GM'].filter((k) => members.some((a) => gmwm.fits[a.label]?.fit?.model.includes(k)
    || (k === 'WN' && gmwm.fits[a.label]?.fit?.whiteNoise)));
  const names = { QN: 'Quantization (QN)', WN: role === 'accel' ? 'Velocity random walk (WN)' : 'Angle random walk (WN)',
    RW: role === 'accel' ? 'Acceleration random walk (RW)' : 'Rate random walk (RW)', DR: 'Drift (DR)', GM: 'Gauss–Markov (GM)' };
  const header = [role === 'accel' ? 'Accelerometer axis' : 'Gyro axis', 'Model', ...kinds.map((k) => names[k]), 'Fit (χ² test)'];
  const units = Object.fromEntries(members.map((a) => [a.label, gmwmDisplayUnits(a)]));
  // One notation per column and quantity (σ_b and τc share the GM column), in the units shown.
  const notation = Object.fromEntries(Object.values(GMWM_VALUES).flat().map(([key, , unit]) => [key, columnNotation(members
    .flatMap((a) => (gmwm.fits[a.label]?.fit?.terms ?? []).filter((t) => t[key] != null)
      .map((t) => gmwmShown(t, key, unit, axisUnitText(a), units[a.label])))
    .flatMap((v) => [v.value, v.low, v.high]))]));
  const rows = members.map((a) => {
    const entry = gmwm.fits[a.label];
    if (!entry?.fit) return [a.label, 'no fit', ...kinds.map(() => '—'), entry?.error ?? '—'];
    const { fit } = entry;
    const u = axisUnitText(a);
    const axisUnits = units[a.label];
    const rejected = fitRejected(fit);
    const cells = kinds.map((kind) => {
      const terms = fit.terms.filter((t) => t.type === kind);
      const parts = [];
      if (kind === 'WN' && fit.whiteNoise) {
        // The N the config files write: WN with the GM under one sample, one interval.
        const [, symbol, unit] = GMWM_VALUES.WN[0];
        const w = fit.whiteNoise;
        const v = gmwmShown({ angleRandomWalk: w.value, low: { angleRandomWalk: w.low }, high: { angleRandomWalk: w.high } }, 'angleRandomWalk', unit, u, axisUnits);
        const shown = formatMeasured(v.value, v.low, v.high, formatNumber, notation.angleRandomWalk);
        parts.push(`${symbol} = ${shown.value} ${v.unit}`, element('br', {}), element('small', { class: 'interval' }, `${shown.low} … ${shown.high}`),
          element('br', {}), element('small', { class: 'sub-sample' }, `the white part: ${terms.length > 0 ? 'WN and ' : ''}the GM under one sample; the config files write it`));
        return element('span', rejected ? { class: 'rejected' } : {}, ...parts);
      }
      if (terms.length === 0) return '—';
      for (const t of terms) {
        for (const [key, symbol, unit] of GMWM_VALUES[kind]) {
          if (parts.length > 0) parts.push(element('br', {}));
          if (t[key] == null) continue;
          if (t.atBound) {
            // The value is 0: its interval is an upper bound alone (none readable: n/a); a GM at
            // its bound has no shape, so its τc (where the search stopped) is not shown.
            if (key === 'tauC') {
              parts.push(`${symbol}: none (the term is at 0)`);
              continue;
            }
            const { high, unit: shownUnit } = gmwmShown(t, key, unit, u, axisUnits);
            parts.push(`${symbol} = 0 ${shownUnit}`, element('br', {}), element('small', { class: 'bound' },
              Number.isFinite(high) && high > 0 ? `upper bound ${formatNumber(Number(high.toPrecision(2)))}` : 'upper bound n/a'));
            continue;
          }
          const v = gmwmShown(t, key, unit, u, axisUnits);
          const shown = formatMeasured(v.value, v.low, v.high, formatNumber, notation[key]);
          parts.push(`${symbol} = ${shown.value} ${v.unit}`, element('br', {}),
            element('small', { class: 'interval' }, `${shown.low} … ${shown.high}`));
        }
        if (t.atBound) parts.push(element('br', {}), element('small', {}, 'at its bound 0: not shown by the data'));
        // A GM shorter than one sample is white noise seen through a filter, not a bias.
        const dt = fit.implied.tau[0];
        if (t.type === 'GM' && !t.atBound && t.tauC < dt) {
          parts.push(element('br', {}), element('small', { class: 'sub-sample' },
            `τc under the sample interval (${formatNumber(dt)} s): white noise seen through a filter, not a bias; the config files count it in N`));
        }
      }
      return element('span', rejected ? { class: 'rejected' } : {}, ...parts);
    });
    return [a.label, fit.model.join(' + '), ...cells, verdictCell(fit)];
  });
  return tableOf(header, rows);
}

/** For 'auto': per axis, the candidates the data support as well as the one chosen. */
function supportedList(axes, gmwm) {
  const items = axes.map((a) => {
    const fit = gmwm.fits[a.label]?.fit;
    const candidates = fit?.candidates ?? [];
    if (candidates.length === 0) return null;
    const lowest = candidates[0].wvic;
    const others = candidates.filter((c) => c.supported && c.model.join() !== fit.model.join())
      .map((c) => `${c.model.join(' + ')} (WVIC +${(c.wvic - lowest).toFixed(1)})`);
    const chosen = candidates.find((c) => c.model.join() === fit.model.join());
    const said = `${a.label}: ${fit.model.join(' + ')} chosen (WVIC +${((chosen?.wvic ?? lowest) - lowest).toFixed(1)} above the lowest; the fewest parameters among the ${others.length + 1} the data support equally, within 4)`;
    return element('li', {}, others.length > 0 ? `${said}; also supported: ${others.join(', ')}.` : `${said}.`);
  }).filter(Boolean);
  return element('div', {}, element('p', { class: 'explain' }, 'Model selection (WVIC, 63 candidate sums of terms):'),
    element('ul', { class: 'used' }, ...items));
}

$('s-model').addEventListener('change', () => {
  $('gmwm-terms').hidden = $('s-model').value !== 'terms';
  resetGmwm();
});
for (const id of [...GMWM_TERM_IDS, 'gm-count', 's-gmwm-robust']) $(id).addEventListener('change', resetGmwm);
$('gmwm-form').addEventListener('submit', (event) => {
  event.preventDefault();
  fitGmwmAll();
});
$('s-gmwm-axis').addEventListener('change', () => {
  if (noiseShown?.gmwm) drawGmwm($('s-gmwm-axis').value);
});

const TERMS = [['quantization', 'Q'], ['angleRandomWalk', 'N'], ['biasInstability', 'B'],
  ['rateRandomWalk', 'K'], ['rateRamp', 'R']];

/** The five terms' names (IEEE Std 952 and 1293), by sensor. */
const TERM_NAMES = {
  gyro: ['Quantization', 'Angle random walk', 'Bias instability', 'Rate random walk', 'Rate ramp'],
  accel: ['Velocity quantization', 'Velocity random walk', 'Bias instability', 'Acceleration random walk', 'Acceleration ramp'],
};

/** The bias-instability floor: 0.664·B (the B term alone), and the fitted Allan deviation's
 * minimum (`minimum`, in the model's unit; N and K add to B there) and its τ, which is what a
 * datasheet's "bias instability" usually quotes. */
function biasFloor(result) {
  const b = result?.model?.biasInstability;
  const fitted = result?.model?.fitted;
  const tau = result?.curve?.tau;
  if (!b || !fitted || !tau || fitted.length !== tau.length) return null;
  let at = 0;
  for (let i = 1; i < fitted.length; i++) if (fitted[i] < fitted[at]) at = i;
  // Lowest at the longest τ: the curve has not turned up within the record.
  const last = at === fitted.length - 1;
  return { factor: 0.664, minimum: fitted[at], tau: tau[at], where: `τ ≈ ${Number(tau[at].toPrecision(3))} s`, note: last ? '(the longest τ: not reached)' : null };
}

/** The coefficients of one Allan result in the units chosen above Table 2, for the sensor and
 * unit the report was made with. */
function coefficientsIn(a, system, settings) {
  if (!a.model) return null;
  if (system === 'gyro') return a.converted;
  const accel = settings.sensor === 'accel';
  const unitOptions = accel ? { sensor: 'accel', accelUnit: settings.accelUnit } : { rateUnit: settings.rateUnit };
  // convertNoiseModel refuses a model with no coefficient (a fit can show none): nothing to convert.
  if (TERMS.every(([key]) => a.model[key] == null)) return Object.fromEntries(TERMS.map(([key]) => [key, null]));
  if (system === 'si') return convertNoiseModel(a.model, { ...unitOptions, system: 'si' });
  const own = accel ? settings.accelUnit : settings.rateUnit;
  const u = UNIT_TEXT[own] ?? own;
  const units = [`${u}·s`, `${u}·√s`, u, `${u}/√s`, `${u}/s`];
  return Object.fromEntries(TERMS.map(([key], j) => [key, a.model[key] && { ...a.model[key], unit: units[j] }]));
}

/** Table 2: the five coefficients of each signal with their intervals, the fit's verdict, and
 * the rate of change. A fit rejected by its test is struck through and said. */
function renderTable2(report) {
  const system = $('s-table2').value;
  const converted = report.allan.map((a) => coefficientsIn(a, system, report.settings));
  const names = TERM_NAMES[report.settings.sensor === 'accel' ? 'accel' : 'gyro'];
  const header = ['Table 2', ...TERMS.map(([key, symbol], j) => {
    const any = converted.find((c) => c?.[key]);
    return `${names[j]} (${symbol})${any ? `, ${any[key].unit}` : ''}`;
  }), 'Fit (χ² test)'];
  const notations = TERMS.map(([key]) => columnNotation(converted.flatMap((c) => (c?.[key] ? [c[key].value, c[key].low, c[key].high] : []))));
  // A degenerate filter output (the core's warning) is struck through as a rejected fit is.
  const untrusted = (a) => a.warning ?? report.filters.find((f) => f.method === a.signal)?.warning;
  const rows = report.allan.map((a, i) => [a.signal === 'raw' ? 'raw record (the sensor)' : untrusted(a) ? `${a.signal} (not to be trusted)` : a.signal,
    ...TERMS.map(([key], j) => {
      const c = converted[i]?.[key];
      if (!c) return a.note ? 'no fit' : '—';
      const shown = formatMeasured(c.value, c.low, c.high, formatNumber, notations[j]);
      const struck = fitRejected(a.model) || untrusted(a);
      return element('span', struck ? { class: 'rejected', ...(untrusted(a) ? { title: `not to be trusted: ${untrusted(a)}` } : {}) } : {},
        shown.value, element('br', {}), element('small', { class: 'interval' }, `${shown.low} … ${shown.high}`));
    }), untrusted(a) ? element('span', { class: 'verdict rejected' }, 'not to be trusted', element('br', {}),
      element('small', {}, 'see the filter section')) : verdictCell(a.model)]);
  for (const f of report.filters.filter((x) => x.note)) rows.push([f.method, 'did not run (see the filter section)', ...TERMS.map(() => '—'), '—']);
  const rejected = report.allan.filter((a) => fitRejected(a.model)).map((a) => (a.signal === 'raw' ? 'the raw record' : a.signal));
  const signal = report.allan.find((b) => b.signal === 'signal');
  const change = report.allan.filter((a) => a.signal !== 'raw' && a.signal !== 'signal').map((a) => {
    if (untrusted(a)) return `${a.signal}: not a result (its output is not to be trusted: see the filter section)`;
    const parts = TERMS.map(([key, symbol]) => {
      const before = signal?.model?.[key]?.value;
      const after = a.model?.[key]?.value;
      return before && after ? `${symbol} ${((100 * (after - before)) / before).toFixed(1)} %` : null;
    }).filter(Boolean);
    return `${a.signal}: ${parts.join(', ') || '—'}`;
  });
  $('allan-headline').replaceChildren(headlineTable(report, converted, names));
  $('allan-body').replaceChildren(
    tableOf(header, rows, 'Table 2'),
    ...(rejected.length === 0 ? [] : [element('p', { class: 'warning' },
      `The IEEE 952 model does not fit ${rejected.join(', ')} (rejected at 1 % by the χ² test on the Allan variances): those coefficients are struck through and are not to be trusted as they stand.`)]),
    ...report.allan.filter(untrusted).map((a) => element('p', { class: 'warning' },
      `The ${a.signal} filter's output is not to be trusted (its slow level is far above the exact filter's: an integrator): its coefficients are struck through, and its rate of change is not a result.`)),
    element('p', { class: 'meta' }, `Rate of change against the signal (the paper's Table 2): ${change.join('; ')}.`),
  );
}

/** A button that acts on a failed filter's advice (the core names its options: r 'mle', guard
 * 'floor'): it sets the page's control for it and runs the analysis again. */
function filterAdvice(note) {
  const actions = [
    [/set r to 'mle'/, 'Run again with R by maximum likelihood', () => { $('s-rsource').value = 'mle'; }],
    [/set guard 'floor'/, 'Run again with the floor safeguard', () => { $('s-guard').value = 'floor'; }],
  ];
  return actions.filter(([pattern]) => pattern.test(note)).map(([, text, set]) => {
    const button = element('button', { type: 'button', class: 'button secondary advice' }, text);
    button.addEventListener('click', () => {
      set();
      if (table) runAnalysis();
    });
    return element('span', {}, ' ', button);
  });
}

/** The headline: the sensor's own record (raw) as a datasheet gives it: angle (velocity)
 * random walk, bias instability as the IEEE coefficient B and as the floor 0.664·B with its τ,
 * rate (acceleration) random walk, each with its interval and unit; and the fit's verdict. */
function headlineTable(report, converted, names) {
  const i = report.allan.findIndex((a) => a.signal === 'raw');
  const raw = report.allan[i];
  if (!raw) return element('p', { class: 'meta' }, 'No Allan result of the raw record.');
  const c = converted[i] ?? {};
  const rejected = fitRejected(raw.model);
  const cell = (v, factor = 1) => {
    if (!v) return raw.note ? 'no fit' : 'not resolved by the data';
    const shown = formatMeasured(factor * v.value, factor * v.low, factor * v.high, formatNumber);
    return element('span', rejected ? { class: 'rejected' } : {}, `${shown.value} ${v.unit}`, element('br', {}),
      element('small', { class: 'interval' }, `${shown.low} … ${shown.high}`));
  };
  const floor = biasFloor(raw);
  const rows = [
    [`${names[1]} (N)`, cell(c.angleRandomWalk)],
    [`${names[2]}, the IEEE 952 coefficient (B)`, cell(c.biasInstability)],
    [`${names[2]}, the B term's floor (0.664·B)`, floor && c.biasInstability
      ? element('span', {}, cell(c.biasInstability, floor.factor), element('br', {}),
        element('small', {}, `the fitted curve's minimum, which datasheets quote: ${formatNumber(Number((floor.minimum * (c.biasInstability.value / raw.model.biasInstability.value)).toPrecision(3)))} ${c.biasInstability.unit} at ${floor.where}`),
        ...(floor.note ? [element('br', {}), element('small', {}, floor.note)] : []))
      : cell(null)],
    [`${names[3]} (K)`, cell(c.rateRandomWalk)],
    ['Fit (χ² test)', verdictCell(raw.model)],
  ];
  const advice = [];
  if (rejected) {
    const button = element('button', { type: 'button', class: 'button secondary', id: 'x-try-gmwm' }, 'Fit a GMWM model instead');
    button.addEventListener('click', tryGmwm);
    const leftOut = leftOutText(raw.model, report.settings.sensor === 'accel' ? 'accel' : 'gyro');
    advice.push(element('p', { class: 'warning' }, 'The IEEE 952 model does not fit the raw record (rejected at 1 %): the values above are struck through and are not to be trusted as they stand. '
      + (leftOut ? `${leftOut} Otherwise, a` : 'A') + ' Gauss–Markov bias, outliers or a drift the five power laws lack may be the cause: the GMWM noise model of section 3 has terms for them. '), button);
  }
  return element('div', { class: 'headline' }, element('h3', {}, 'The sensor at a glance (the raw record)'),
    tableOf(['Term', 'Value (interval)'], rows, 'The sensor at a glance'), ...advice);
}

/** The advice of a rejected IEEE 952 fit, acted on: the GMWM part with its terms chosen by
 * WVIC, fitted (when the record is still held) and scrolled to. */
function tryGmwm() {
  $('s-model').value = 'auto';
  $('s-model').dispatchEvent(new Event('change'));
  $('gmwm').scrollIntoView({ block: 'start' });
  if (!$('fit-gmwm').disabled) fitGmwmAll();
  else $('gmwm-status').textContent = 'The GMWM fit needs the record: load it again (or analyse it) to fit the model.';
}

const chartUrls = {};

/** The Allan charts' text alternative for one curve: its resolved terms with their units (and
 * digits, as the tables write them); N, B and K always, said when not resolved, if `required`
 * (the sensor's own record); or why there is no fit. */
function coefficientsText(converted, role, note, required = true) {
  if (!converted) return note ? 'no fit' : 'no model';
  const names = TERM_NAMES[role === 'accel' ? 'accel' : 'gyro'];
  const parts = TERMS.map(([key, symbol], j) => {
    const c = converted[key];
    if (c) return `${names[j]} (${symbol}) ${formatMeasured(c.value, c.low, c.high, formatNumber).value} ${c.unit}`;
    return required && 'NBK'.includes(symbol) ? `${names[j]} (${symbol}) not resolved` : null;
  }).filter(Boolean);
  return parts.join(', ') || 'no term resolved';
}

/** A correlogram's text alternative: the first lags' values and the lags outside `bandName`. */
function correlogramText(name, { values, band }, bandName) {
  const lags = [...values.keys()].slice(1);
  const outside = lags.filter((k) => Math.abs(values[k]) > (band[k] ?? Infinity));
  const first = lags.slice(0, 3).map((k) => `lag ${k}: ${Number.isFinite(values[k]) ? values[k].toFixed(3) : '—'}`).join(', ');
  return `${name} at lags 1 to ${lags.length}; ${first}; ${outside.length} of ${lags.length} lags outside the 5 % ${bandName}`
    + `${outside.length ? ` (${outside.slice(0, 8).join(', ')}${outside.length > 8 ? ', …' : ''})` : ''}.`;
}

/** The order grid's lowest cell, and the other cells within 2 of it (a difference of AIC or BIC
 * under 2 is no clear preference), nearest first. */
function gridOrders(values) {
  let best = null;
  values.forEach((row, p) => row.forEach((v, q) => { if (v != null && (best == null || v < best.v)) best = { p, q, v }; }));
  const nearTies = [];
  values.forEach((row, p) => row.forEach((v, q) => {
    if (best && v != null && (p !== best.p || q !== best.q) && v - best.v <= 2) nearTies.push({ p, q, delta: v - best.v });
  }));
  return { best, nearTies: nearTies.sort((a, b) => a.delta - b.delta) };
}

/** A difference from the grid's lowest, as its cells write it (src/plot/mod.rs, delta_label). */
function formatDelta(delta) {
  if (delta === 0) return '0';
  return `+${delta.toFixed(delta < 10 ? 2 : delta < 100 ? 1 : 0)}`;
}

/** The order grid's text alternative: the chosen order and its criterion, the lowest, the
 * orders within 2 of it, and the cells that failed with their reasons. */
function gridText(criterion, values, fit, failures = []) {
  const { best, nearTies } = gridOrders(values);
  const chosen = values[fit.p]?.[fit.q];
  const ties = nearTies.length
    ? `; within 2 of the lowest: ${nearTies.map(({ p, q, delta }) => `ARMA(${p}, ${q}) (${formatDelta(delta)})`).join(', ')}`
    : best ? '; no other order within 2 of the lowest' : '';
  const failed = failures.length
    ? `; failed: ${failures.map(({ p, q, message }) => `ARMA(${p}, ${q}) (${message})`).join(', ')}`
    : '';
  return `${criterion} for p 0 to ${values.length - 1} and q 0 to ${(values[0]?.length ?? 1) - 1}, each cell its difference from the lowest; `
    + `chosen ARMA(${fit.p}, ${fit.q})${chosen != null ? ` at ${chosen.toFixed(1)}` : ''}`
    + `${best ? `; lowest ARMA(${best.p}, ${best.q}) at ${best.v.toFixed(1)}` : ''}${ties}${failed}.`;
}

/** Shows a chart as an image of its SVG (an <img>, so the page's style policy need not allow
 * the SVG's inline styles). `alt`, its text alternative, states the key values (the caption
 * under it says what it shows: a text, or a list of texts and nodes, when `alt` is given). */
function draw(id, svg, caption, alt = caption) {
  charts[id] = svg;
  if (chartUrls[id]) {
    if (retiredUrls) retiredUrls.push(chartUrls[id]);
    else URL.revokeObjectURL(chartUrls[id]);
  }
  chartUrls[id] = URL.createObjectURL(new Blob([svg], { type: 'image/svg+xml' }));
  const image = element('img', { class: 'chart', src: chartUrls[id], alt });
  $(id).replaceChildren(image, element('figcaption', {}, ...[caption].flat()));
}

/** A table in its scroll box. `name` names the box for keyboard and screen-reader users (it
 * is focusable, so that a table wider than the screen can be scrolled without a mouse); by
 * default the first header, when it says what the table is. */
function tableOf(header, rows, name = header[0] || 'Table') {
  const head = element('thead', {}, element('tr', {}, ...header.map((h) => element('th', { scope: 'col' }, h))));
  const body = element('tbody', {}, ...rows.map((r) => element('tr', {},
    ...r.map((cell, i) => (i === 0 ? element('th', { scope: 'row' }, cell) : element('td', {}, cell))))));
  return element('div', { class: 'table-scroll', tabindex: '0', role: 'region', 'aria-label': name },
    stackable(element('table', {}, head, body)));
}

/** Lets `table` stack on a phone (style.css, table.stack): each cell gets its column's header
 * as data-label, and every part its table role, which display: block would otherwise drop. */
function stackable(table) {
  table.classList.add('stack');
  table.setAttribute('role', 'table');
  const labels = [...(table.tHead?.rows[0]?.cells ?? [])].map((th) => th.textContent.trim());
  for (const group of [table.tHead, ...table.tBodies]) group?.setAttribute('role', 'rowgroup');
  for (const row of table.rows) {
    row.setAttribute('role', 'row');
    for (const [i, cell] of [...row.cells].entries()) {
      const header = cell.tagName === 'TH';
      cell.setAttribute('role', header ? (cell.scope === 'row' ? 'rowheader' : 'columnheader') : 'cell');
      if (!header && labels[i] && !cell.hasAttribute('colspan')) cell.dataset.label = labels[i];
    }
  }
  return table;
}

function element(tag, attributes, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attributes)) node.setAttribute(key, value);
  node.append(...children.filter((c) => c != null));
  return node;
}

const sub = (k) => String(k).replace(/\d/g, (d) => '₀₁₂₃₄₅₆₇₈₉'[d]);

/** Seven significant digits, exponent form outside 1e-3…1e7; a dash for NaN (e.g. the
 * skewness of a constant column). */
function formatNumber(value) {
  if (!Number.isFinite(value)) return '—';
  if (value === 0) return '0';
  const magnitude = Math.abs(value);
  if (magnitude < 1e-3 || magnitude >= 1e7) return value.toExponential(6);
  return String(Number(value.toPrecision(7)));
}

function formatP(p) {
  if (!Number.isFinite(p)) return '—';
  return p < 1e-4 ? '< 0.0001' : p.toFixed(4);
}

/** A unit-root test's p-value as written: beyond the end of the table it is read from a
 * bound, never the end value as if exact. KPSS's p is interpolated in 0.01 … 0.10
 * (`pValueBeyondTable` says which way); ADF's MacKinnon p is 1 only past τ = 2.74, where it is
 * above 0.999 (and 0 below τ = −18.83, which formatP writes "< 0.0001"). */
function formatTestP(test) {
  if (test.pValueBeyondTable === 'greater') return `> ${test.pValue.toFixed(2)}`;
  if (test.pValueBeyondTable === 'smaller') return `< ${test.pValue.toFixed(2)}`;
  if (test.pValue === 1) return '> 0.999';
  return formatP(test.pValue);
}

function formatBytes(n) {
  if (n < 1024) return `${n} B`;
  if (n < 1024 ** 2) return `${(n / 1024).toFixed(1)} KiB`;
  return `${(n / 1024 ** 2).toFixed(1)} MiB`;
}

// ---- export and share ---------------------------------------------------------------------

function download(name, type, content) {
  const url = URL.createObjectURL(new Blob([content], { type }));
  const a = element('a', { href: url, download: name });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

function baseName() {
  return (shown?.column ?? 'gyro').replace(/[^\w.-]+/g, '_');
}

async function svgToPng(svg) {
  const image = new Image();
  const url = URL.createObjectURL(new Blob([svg], { type: 'image/svg+xml' }));
  try {
    image.src = url;
    await image.decode();
    const canvas = element('canvas', { width: String(image.width * 2), height: String(image.height * 2) });
    const context = canvas.getContext('2d');
    context.scale(2, 2);
    context.fillStyle = '#fff';
    context.fillRect(0, 0, image.width, image.height);
    context.drawImage(image, 0, 0);
    return await new Promise((resolve) => canvas.toBlob(resolve, 'image/png'));
  } finally {
    URL.revokeObjectURL(url);
  }
}

function updateShareLink(full) {
  const state = { ...full };
  const hash = `#${encodeURIComponent(JSON.stringify(state))}`;
  $('share-link').href = hash;
  $('share-link').textContent = `${location.href.split('#')[0]}${hash.length > 80 ? `${hash.slice(0, 77)}…` : hash}`;
  history.replaceState(null, '', hash);
}

async function importReport(file) {
  const gen = ++generation;
  setState('working');
  const before = snapshotView();
  try {
    const saved = JSON.parse(await file.text());
    if (!saved?.report?.settings || !saved.plots) throw new Error('not a gyrokit report (no settings or plots)');
    // Checked in full before anything is replaced: a report that fails leaves the view as it was.
    checkReport(saved.report, saved.plots);
    await chartsReady;
    if (gen !== generation) return;
    const savedTable = saved.report.table ? withLabels(saved.report.table, {}) : null;
    if (savedTable) renderTable(savedTable, `${file.name} (a saved report)`);
    const used = Array.isArray(saved.report.used) ? saved.report.used.filter((line) => typeof line === 'string') : [];
    render(saved.report, saved.plots, used);
    before.commit();
    shown = { report: saved.report, plots: saved.plots, settings: saved.settings, column: saved.report.column, saved: true,
      table: savedTable ? summaryOf : null, used };
    results = {};
    resultsTable = null;
    // The noise models shown before are another record's: they go. The report's raw-record
    // entry is the noise model of its axis (the same result as the noise step's), so that
    // section and its config exports come back for that axis.
    restoreReportNoise(saved, used);
    $('link-check').hidden = true;
    $('x-csv').disabled = false;
    $('axis-bar').hidden = true;
    window.gyrokit.report = saved.report;
    window.gyrokit.reports = saved.report.column ? { [saved.report.column]: saved.report } : {};
    window.gyrokit.settings = saved.settings;
    if (isPlain(saved.settings)) updateShareLink(saved.settings);
    else history.replaceState(null, '', location.pathname + location.search);
    // The form takes the report's settings. The record behind it is the report's: the demo's
    // is simulated again (so that Analyse and the CSV export work at once); a file's is asked
    // for, and checked against the report's identity when loaded, as a share link's is.
    const note = await restoreReportRecord(saved, savedTable, gen);
    if (gen !== generation) return;
    showStatus(`${file.name}: a saved report, shown as it was; its settings are in the form.${note}`);
    setState('done');
  } catch (error) {
    if (gen !== generation) return;
    before.restore();
    const message = error instanceof SyntaxError ? `not JSON (${error.message})` : error.message;
    showError(`${file.name}: ${message}. What was shown before is kept.`.replace(/\.\. What/, '. What'));
  }
}

/** The noise-model section of a saved report: its one axis, from the report's raw entry; hidden
 * when the report has none (or it cannot be drawn). */
function restoreReportNoise(saved, used) {
  noiseShown = null;
  delete document.body.dataset.noise;
  $('noise').hidden = true;
  $('kalibr').hidden = true;
  const raw = saved.report.allan.find((a) => a.signal === 'raw');
  const column = saved.report.column;
  const settings = isPlain(saved.settings) ? saved.settings : {};
  const s = saved.report.settings;
  if (!raw || typeof column !== 'string') return;
  const role = settings.roles?.[column] ?? (s.sensor === 'accel' ? 'accel' : 'gyro');
  const unit = settings.units?.[column] ?? (role === 'accel' ? s.accelUnit : s.rateUnit);
  // Every axis's noise model when the report holds them (reports since they were saved), else
  // the one axis of its method.
  const every = savedNoise(saved.noiseModel?.noise);
  try {
    if (every) {
      renderNoise(every.noise, every.axes,
        [...used, `from the saved report: the noise models of its ${every.axes.length} ${every.axes.length > 1 ? 'axes' : 'axis'}, not computed again`], s.rate);
    } else {
      renderNoise({ [column]: raw }, [{ label: column, role, unit }],
        [...used, `from the saved report: the noise model of “${column}”, the one axis it holds`], s.rate);
    }
    document.body.dataset.noise = 'done';
  } catch {
    noiseShown = null;
    $('noise').hidden = true;
    return;
  }
  restoreReportGmwm(saved.noiseModel, settings, used);
}

/** A saved report's noise results of every axis, checked: { noise, axes } or null (none, or
 * not in the form this page writes: the report's one axis is shown then). */
function savedNoise(saved) {
  if (!isPlain(saved)) return null;
  const entries = Object.entries(saved);
  const fine = entries.length > 0 && entries.every(([, r]) => isPlain(r) && ['gyro', 'accel'].includes(r.role)
    && typeof r.unit === 'string' && isPlain(r.curve) && Array.isArray(r.curve.tau) && Array.isArray(r.curve.dev)
    && r.curve.tau.length === r.curve.dev.length && (r.model === null || isPlain(r.model)) && (r.converted === null || isPlain(r.converted))
    && (r.model === null || Array.isArray(r.model.fitted)));
  if (!fine) return null;
  return {
    noise: Object.fromEntries(entries.map(([label, { curve, model, converted, note }]) => [label, { curve, model, converted, note }])),
    axes: entries.map(([label, r]) => ({ label, role: r.role, unit: r.unit })),
  };
}

/** The GMWM noise model a saved report recorded (its noiseModel), shown as it was and written
 * into the config files, as before the report was saved; not fitted again (the report holds no
 * data). One that cannot be read is said so, and the configs stay with the IEEE 952 fit. */
function restoreReportGmwm(saved, settings, used) {
  if (saved?.fit !== 'fitGmwm') return;
  let gmwm;
  try {
    gmwm = savedGmwm(saved, settings);
  } catch (error) {
    $('s-model').value = 'ieee';
    $('gmwm-terms').hidden = true;
    $('gmwm-status').textContent = `This report's GMWM noise model was not restored (${error.message}): `
      + 'the config files are written from the IEEE 952 fit of the report\'s axis, not from the GMWM fit it recorded.';
    return;
  }
  noiseShown.gmwm = { ...gmwm, used: [...used, `from the saved report: the GMWM fit it recorded of ${gmwm.axes.length} ${gmwm.axes.length > 1 ? 'axes' : 'axis'}, not fitted again`] };
  // The form says the model shown.
  setGmwmForm(gmwm);
  try {
    renderGmwm();
  } catch (error) {
    resetGmwm();
    $('gmwm-status').textContent = `This report's GMWM noise model could not be shown (${error.message}): `
      + 'the config files are written from the IEEE 952 fit of the report\'s axis, not from the GMWM fit it recorded.';
    return;
  }
  $('gmwm-status').textContent += ' Restored from the saved report, as it was fitted (to fit it again, load the record).';
  document.body.dataset.gmwm = 'done';
}

/** A saved report's GMWM noise model checked: { choice, robust, axes, fits }, or an error that
 * names what is wrong. */
function savedGmwm(saved, settings) {
  const terms = Object.keys(GMWM_VALUES);
  const choice = saved.choice;
  if (!(choice === 'auto' || (Array.isArray(choice) && choice.length > 0 && choice.every((t) => terms.includes(t))))) {
    throw new Error(`its choice of terms, ${JSON.stringify(choice)}, is not 'auto' or a list of ${terms.join(', ')}`);
  }
  if (typeof saved.robust !== 'boolean') throw new Error('its robust option is not true or false');
  if (!isPlain(saved.axes) || Object.keys(saved.axes).length === 0) throw new Error('it has no axes');
  const roles = isPlain(saved.roles) ? saved.roles : settings.roles ?? {};
  const units = isPlain(saved.units) ? saved.units : settings.units ?? {};
  const wavelets = isPlain(saved.wavelets) ? saved.wavelets : {};
  const isNumbers = (v) => Array.isArray(v) && v.every((x) => typeof x === 'number' || x === null);
  const axes = [];
  const fits = {};
  for (const [label, fit] of Object.entries(saved.axes)) {
    const role = roles[label];
    if (role !== 'gyro' && role !== 'accel') throw new Error(`the role of “${label}” is not recorded`);
    if (typeof units[label] !== 'string') throw new Error(`the unit of “${label}” is not recorded`);
    axes.push({ label, role, unit: units[label] });
    if (isPlain(fit) && typeof fit.error === 'string') {
      fits[label] = { error: fit.error };
      continue;
    }
    const valid = isPlain(fit) && Array.isArray(fit.model) && fit.model.every((t) => terms.includes(t))
      && Array.isArray(fit.terms) && fit.terms.every((t) => isPlain(t) && terms.includes(t.type) && isPlain(t.low) && isPlain(t.high))
      && isPlain(fit.implied) && isNumbers(fit.implied.tau) && isNumbers(fit.implied.wv) && (fit.gof == null || isPlain(fit.gof));
    if (!valid) throw new Error(`the fit of “${label}” is not a GMWM fit (model, terms, implied)`);
    const wavelet = wavelets[label];
    const drawable = isPlain(wavelet) && ['tau', 'wv', 'low', 'high'].every((k) => isNumbers(wavelet[k]));
    fits[label] = drawable ? { fit, wavelet } : { fit };
  }
  return { choice, robust: saved.robust, axes, fits };
}

/** The record of a saved report's settings, for the form and the CSV export: the demo's is
 * simulated again into the worker; a file's becomes the pending link. Fills the form; returns
 * a sentence for the status line. */
async function restoreReportRecord(saved, savedTable, gen) {
  const settings = isPlain(saved.settings) ? saved.settings : null;
  const recorded = isPlain(settings?.source) ? settings.source : null;
  table = null;
  source = null;
  pendingLinked = null;
  let formTable = savedTable;
  let note = '';
  const demo = recorded?.kind === 'demo' && Number.isInteger(recorded.seed) && recorded.seed >= 0
    && Number.isInteger(recorded.n) && recorded.n >= 1000 && recorded.n <= MAX_METHOD_SAMPLES
    && typeof recorded.rate === 'number' && recorded.rate > 0 && Number.isFinite(recorded.rate);
  if (demo) {
    const next = { kind: 'demo', seed: recorded.seed, n: recorded.n, rate: recorded.rate };
    try {
      await coreReady;
      const loaded = await callWorkerFor(next);
      if (gen !== generation) return '';
      source = next;
      table = withLabels(loaded);
      formTable = table;
      $('demo-seed').value = String(next.seed);
      note = ' The demo record was simulated again (seed ' + next.seed + '): Analyse and every export work.';
    } catch (error) {
      if (gen !== generation) return '';
      note = ` The demo record could not be simulated again (${error.message}): its filtered series cannot be exported.`;
    }
  } else if (recorded?.kind === 'file' && settings) {
    pendingLinked = settings;
    pendingFrom = 'report';
    note = ` The report holds no data: load ${recorded.name ?? 'its record'} to analyse it again or to export its filtered series.`;
  }
  if (formTable && settings) fillSettings(formTable, settings, 'report');
  return note;
}

/** The analyze settings of a saved report's (or link's) settings: without the page's own fields. */
function coreSettings(settings) {
  const { columns: _c, roles: _r, units: _u, timeUnit: _t, column: _col, source: _s, ...core } = settings;
  return core;
}

/** The numbers of a report that the filtered series come from, as JSON writes them (NaN and
 * ±∞ as null), for comparing a recomputation with a saved report. */
function reportNumbers(report) {
  return JSON.stringify({ fit: report.fit, r: report.r, table1: report.table1 },
    (_, value) => (ArrayBuffer.isView(value) ? Array.from(value) : value));
}

/** The CSV of a saved report: the filtered series computed again from its record (loaded in
 * the first worker) with its settings, exported only if they give the report's numbers. */
/** The method's values behind the filtered series, for the CSV's comment lines: the settings
 * that shape them, the model fitted and the one the filters ran on, R and its source (full
 * precision: the file alone says how it was made). */
function methodLines(report) {
  const s = report.settings;
  const f = report.fit;
  const full = (v) => (v == null ? 'null' : Number(v).toPrecision(12));
  const model = (m) => [...m.ar.map((v, i) => `φ${i + 1} ${full(v)}`), ...m.ma.map((v, i) => `θ${i + 1} ${full(v)}`),
    `σ² ${full(m.sigma2)}`].join(', ');
  const fm = report.filterModel;
  return [
    `prepared: ${s.difference} difference(s), mean removed; ${report.prepared.n} values`,
    `model: ARMA(${f.p}, ${f.q}) by ${f.method} on ${f.samples} values${f.converged ? '' : ` (${modelProblem(f)})`}: ${model(f)}`,
    ...(fm ? [`filters ran on: ${model(fm)}`] : []),
    `R ${full(report.r)} (${report.rSource}${report.rSource === 'paper' ? `, r = ${s.rFraction}` : ''}); adaptive ρ ${s.rho}; safeguard ${s.guard}`,
  ];
}

async function savedReportCsv() {
  const { report, settings, column } = shown;
  const recorded = settings?.source;
  if (!recorded || !table || !source || source.kind !== recorded.kind
    || (source.kind === 'demo' && (source.seed !== recorded.seed || source.n !== recorded.n || source.rate !== recorded.rate))) {
    throw new Error(recorded?.kind === 'file'
      ? `the report holds no data: load ${recorded.name ?? 'its record'} (it is checked against the report's SHA-256), and the analysis runs again with the report's settings`
      : 'the report names no record this page can compute its filtered series from');
  }
  const index = table.indexOf.get(column);
  if (index == null) throw new Error(`the record has no column “${column}”`);
  const axis = { label: column, index, role: settings.roles?.[column] ?? 'gyro', unit: settings.units?.[column] ?? report.settings?.rateUnit ?? null };
  const gen = ++generation;
  setState('working');
  try {
    showProgress(0, `Computing the filtered series of “${column}” again…`);
    const again = await callWorker('analyze', { index, settings: axisSettings(coreSettings(settings), axis) }, {
      onProgress: ({ fraction }) => { if (gen === generation) showProgress(fraction, `Computing the filtered series of “${column}” again…`); },
    });
    if (gen !== generation) return null;
    if (reportNumbers(again.report) !== reportNumbers(report)) {
      throw new Error('the record gives other numbers than the saved report (it was made by another version of gyrokit, or edited): '
        + 'press Analyse to analyse the record again, then export');
    }
    const csv = await callWorker('exportCsv', { index, used: [...(shown.used ?? []), ...methodLines(report)] });
    if (gen !== generation) return null;
    return csv;
  } finally {
    if (gen === generation) {
      $('progress').hidden = true;
      setState('done');
    }
  }
}

/** The parts of the view that showing a report replaces, saved so that a failure can put them
 * back: `restore()` puts them back, `commit()` drops the saved copy. */
function snapshotView() {
  const ids = ['table-meta', 'warnings', 'prepare-body', 'acf-plot', 'pacf-plot', 'grid-plot', 'estimate-body',
    'filter-plot', 'filter-body', 'allan-plot', 'allan-headline', 'allan-body'];
  const sections = ['columns', 'prepare', 'identify', 'estimate', 'filter', 'allan', 'share'];
  const nodes = Object.fromEntries(ids.map((id) => [id, [...$(id).childNodes]]));
  const body = [...$('summary').tBodies[0].childNodes];
  const hidden = Object.fromEntries(sections.map((id) => [id, $(id).hidden]));
  const savedCharts = { ...charts };
  const savedUrls = { ...chartUrls };
  retiredUrls = [];
  return {
    restore() {
      for (const id of ids) $(id).replaceChildren(...nodes[id]);
      $('summary').tBodies[0].replaceChildren(...body);
      for (const id of sections) $(id).hidden = hidden[id];
      for (const [id, url] of Object.entries(chartUrls)) if (url !== savedUrls[id]) URL.revokeObjectURL(url);
      Object.assign(charts, savedCharts);
      Object.assign(chartUrls, savedUrls);
      retiredUrls = null;
    },
    commit() {
      for (const url of retiredUrls ?? []) URL.revokeObjectURL(url);
      retiredUrls = null;
    },
  };
}

/** Object URLs of replaced charts, kept (not revoked) while a report import may still fail. */
let retiredUrls = null;

/** Throws an Error that says, in a sentence, what in a saved report cannot be shown. */
function checkReport(report, plots) {
  const fail = (text) => { throw new Error(`the report cannot be shown: ${text}`); };
  const isObject = (v) => v != null && typeof v === 'object' && !Array.isArray(v);
  const numbers = (v, path, bound = 1e300) => {
    if (!Array.isArray(v)) fail(`${path} is not an array of numbers`);
    for (const [i, x] of v.entries()) {
      if (x !== null && typeof x !== 'number') fail(`${path}[${i}] is ${JSON.stringify(x)?.slice(0, 40)}, not a number`);
      if (typeof x === 'number' && Number.isFinite(x) && Math.abs(x) > bound) fail(`${path}[${i}] = ${x} is too large to draw (the limit is ${bound})`);
    }
  };
  const objects = (v, path, keys) => {
    if (!isObject(v)) fail(`${path} is missing or not an object`);
    for (const k of keys) if (!isObject(v[k])) fail(`${path}.${k} is missing or not an object`);
  };
  const s = report.settings;
  if (!isObject(s)) fail('settings is not an object');
  if (typeof s.rateUnit !== 'string') fail('settings.rateUnit is not a text');
  if (typeof s.rate !== 'number' || !(s.rate > 0) || !Number.isFinite(s.rate)) fail(`settings.rate is ${JSON.stringify(s.rate)}, not a positive sample rate`);
  if (!Number.isInteger(s.difference) || s.difference < 0) fail(`settings.difference is ${JSON.stringify(s.difference)}, not a difference order`);
  objects(report, 'report', ['raw', 'prepared', 'tests', 'acf', 'pacf', 'fit']);
  objects(report.tests, 'tests', ['adf', 'kpss', 'jarqueBera', 'ljungBox']);
  // Absent in a report saved before the raw record was tested.
  if (report.tests.raw != null) objects(report.tests.raw, 'tests.raw', ['adf', 'kpss']);
  for (const k of ['acf', 'pacf']) {
    numbers(report[k].values, `${k}.values`, 1e6);
    numbers(report[k].band, `${k}.band`, 1e6);
  }
  const f = report.fit;
  if (!Number.isInteger(f.p) || !Number.isInteger(f.q) || f.p < 0 || f.q < 0) fail('fit.p and fit.q are not orders');
  numbers(f.ar, 'fit.ar');
  numbers(f.ma, 'fit.ma');
  if (f.stdErrors != null) numbers(f.stdErrors, 'fit.stdErrors');
  objects(f, 'fit', ['residualLjungBox', 'residualJarqueBera']);
  if (report.grid != null) {
    if (typeof s.criterion !== 'string' || !Array.isArray(report.grid[s.criterion])) fail(`grid has no table for the criterion ${JSON.stringify(s.criterion)}`);
    for (const [i, row] of report.grid[s.criterion].entries()) numbers(row, `grid.${s.criterion}[${i}]`);
  }
  if (!Array.isArray(report.filters) || !report.filters.every(isObject)) fail('filters is not a list of filter results');
  if (!Array.isArray(report.table1) || !report.table1.every(isObject)) fail('table1 is not a list of rows');
  if (!Array.isArray(report.allan) || !report.allan.every((a) => isObject(a) && isObject(a.curve))) fail('allan is not a list of Allan results with curves');
  if (!isObject(plots) || !isObject(plots.signal) || !Array.isArray(plots.filters)) fail('plots has no signal or filters');
  const series = [['plots.signal', plots.signal], ...plots.filters.map((p, i) => [`plots.filters[${i}]`, p])];
  for (const [path, p] of series) {
    if (!isObject(p)) fail(`${path} is not an object`);
    numbers(p.index, `${path}.index`, 1e15);
    numbers(p.value, `${path}.value`);
    if (p.index.length !== p.value.length) fail(`${path}.index and .value differ in length`);
    const last = Math.max(0, ...p.index.slice(-1));
    if (!((last + s.difference) / s.rate <= 1e300)) fail(`${path}: the time axis would pass 1e300 s at settings.rate = ${s.rate}`);
  }
  if (report.table != null) {
    const t = report.table;
    if (!isObject(t) || !Array.isArray(t.columns) || !Array.isArray(t.stats) || !t.stats.every(isObject)
      || t.stats.length !== t.columns.length || !Array.isArray(t.warnings ?? [])) fail('table is not a record summary (columns, stats, warnings)');
  }
}

$('x-json').addEventListener('click', () => {
  const report = window.gyrokit.report;
  download(`${baseName()}-report.json`, 'application/json',
    // Typed arrays as plain arrays (JSON would write them as objects of indices).
    JSON.stringify({ gyrokit: 1, settings: window.gyrokit.settings, report, plots: shown.plots, noiseModel: noiseModelExport() },
      (_, value) => (ArrayBuffer.isView(value) ? Array.from(value) : value)));
});
/** The noise model the config files are written from, for the report: which fit, and per axis
 * its model (the GMWM fits without their candidates' list, which the fit names). */
function noiseModelExport() {
  if (!noiseShown) return null;
  const { gmwm, noise } = noiseShown;
  const axes = gmwm ? gmwm.axes : noiseShown.axes;
  const fit = gmwm ? 'fitGmwm' : 'fitNoiseModel';
  const perAxis = Object.fromEntries(axes.map((a) => [a.label, gmwm ? (gmwm.fits[a.label]?.fit ?? { error: gmwm.fits[a.label]?.error }) : noise[a.label].model ?? null]));
  // With GMWM, what reopening the report needs to show the fit as it was: each axis's role and
  // unit (the configs' units) and the measured wavelet variance (its chart).
  const gmwmParts = gmwm ? {
    choice: gmwm.choice,
    robust: gmwm.robust,
    roles: Object.fromEntries(axes.map((a) => [a.label, a.role])),
    units: Object.fromEntries(axes.map((a) => [a.label, a.unit])),
    wavelets: Object.fromEntries(axes.filter((a) => gmwm.fits[a.label]?.wavelet).map((a) => [a.label, gmwm.fits[a.label].wavelet])),
  } : {};
  // Every axis's Allan result (curve, fit, converted terms), so that reopening the report shows
  // every axis and writes the same config files (the report's method holds one axis's).
  const every = Object.fromEntries(noiseShown.axes.map((a) => {
    const { curve, model, converted, note } = noise[a.label] ?? {};
    return [a.label, { role: a.role, unit: a.unit, curve, model: model ?? null, converted: converted ?? null, note: note ?? null }];
  }));
  return { fit, name: fitName(gmwm), ...gmwmParts, axes: perAxis, noise: every };
}
$('x-csv').addEventListener('click', async () => {
  try {
    if (shown?.saved) {
      const csv = await savedReportCsv();
      if (csv == null) return;
      download(`${baseName()}-filtered.csv`, 'text/csv', csv);
      showStatus('The filtered series, computed again from the record with the report\'s settings (they give the report\'s numbers), are downloaded.');
      return;
    }
    const index = shown?.table?.indexOf?.get(shown.column);
    const computer = results[shown?.column]?.computer;
    if (index == null || !computer) throw new Error('the filtered series are kept only for an analysis run on this page, not for a saved report');
    const failed = (shown.report?.filters ?? []).filter((f) => f.note).map((f) => `${f.method}: did not run (${f.note}); no column`);
    download(`${baseName()}-filtered.csv`, 'text/csv', await computer.call('exportCsv',
      { index, used: [...(shown.used ?? []), ...methodLines(shown.report), ...failed] }));
  } catch (error) {
    if (error.message === 'cancelled') return; // a newer request owns the status
    showStatus(`The filtered series could not be exported: ${error.message}`);
  }
});
$('x-svg').addEventListener('click', () => {
  for (const [id, svg] of Object.entries(charts)) download(`${baseName()}-${id}.svg`, 'image/svg+xml', svg);
});
$('x-png').addEventListener('click', async () => {
  for (const [id, svg] of Object.entries(charts)) download(`${baseName()}-${id}.png`, 'image/png', await svgToPng(svg));
});
/** The config-file buttons of the noise section: each names its format and file. */
const CONFIG_BUTTONS = [...document.querySelectorAll('#noise button[data-format]')];
for (const button of CONFIG_BUTTONS) {
  button.addEventListener('click', () => {
    const box = $('kalibr');
    let ok = true;
    try {
      box.textContent = configText(button.dataset.format);
    } catch (error) {
      box.textContent = `# ${error.message}`;
      ok = false;
    }
    box.hidden = false;
    box.dataset.format = button.dataset.format;
    if (ok) download(`${baseName()}-${button.dataset.file}`, 'text/plain', box.textContent);
  });
}

/** A navigation filter's config from the noise models of every axis (each sensor's largest
 * axis), with the values used as comments. Kalibr's is kalibrYaml's text. */
function configText(format) {
  if (!noiseShown) throw new Error('no noise model yet');
  const { noise, gmwm } = noiseShown;
  const axes = gmwm ? gmwm.axes : noiseShown.axes;
  const used = gmwm?.used ?? noiseShown.used;
  const of = (role) => axes.filter((a) => a.role === role);
  const unitOf = (role) => {
    // The unit the models were fitted in (increments were analysed as rates).
    const units = [...new Set(of(role).map((a) => rateUnitOf(role, a.unit)))];
    if (units.length > 1) throw new Error(`the ${role} axes have different units (${units.join(', ')}): a filter takes one model per sensor`);
    return units[0];
  };
  // An axis without a fit stays in its place (null): the files keep the axes' names and say
  // which is missing; a dropped axis would relabel the others.
  const fitOf = (a) => {
    if (!gmwm) return { model: noise[a.label].model ?? null, reason: noise[a.label].note };
    const entry = gmwm.fits[a.label];
    return { model: entry?.fit ?? null, reason: entry?.error ? `GMWM: ${entry.error}` : 'no GMWM fit' };
  };
  const modelOf = (a) => fitOf(a).model;
  const { input, warnings: missing } = configModels(axes, fitOf);
  // Kalibr and OpenVINS write the rate (update_rate); VINS-Fusion's keys are per sample at it.
  const options = ['kalibr', 'openvins', 'vins-fusion'].includes(format) ? { rate: noiseShown.rate } : {};
  // A ROS log's topic read is the IMU's topic (rostopic, imu_topic), not a placeholder.
  if (['kalibr', 'openvins', 'vins-fusion'].includes(format) && table?.topic && ['ros1', 'mcap', 'ros2-db3'].includes(table.format)) {
    options.topic = table.topic;
  }
  const inflation = Number($('s-inflation').value || 1);
  if (!(inflation >= 1 && Number.isFinite(inflation))) throw new Error(`the inflation factor must be a number ≥ 1 (1: off), found “${$('s-inflation').value}”`);
  if (inflation !== 1) options.inflation = inflation;
  if (input.gyro) options.rateUnit = unitOf('gyro');
  if (input.accel) options.accelUnit = unitOf('accel');
  if (!input.gyro && !input.accel) throw new Error('no axis has a fitted noise model');
  const text = format === 'kalibr' ? kalibrYaml(input, options) : filterConfig(input, { format, ...options });
  const rejected = axes.filter((a) => fitRejected(modelOf(a))).map((a) => a.label);
  const warning = rejected.length === 0 ? []
    : [`WARNING: the noise model of ${rejected.join(', ')} is rejected by its goodness-of-fit test at 1 %; the values below from it are not to be trusted as they stand`];
  const comments = [...missing, ...warning, `noise model: ${fitName(gmwm)}`, ...used].map((line) => `# ${line}`).join('\n');
  // OpenCV's reader (OpenVINS) needs its %YAML line first.
  const directive = text.match(/^%YAML[^\n]*\n/)?.[0] ?? '';
  return `${directive}${comments}\n${text.slice(directive.length)}`;
}

// ---- a demo file of the user's own record (issue 21, point 9) -------------------------------

/** The id of the record a demo file carries. */
const RECORD_ID = 'gyrokit-record';

/** Bytes as base64, in slices (String.fromCharCode takes a bounded number of arguments). */
function toBase64(bytes) {
  let text = '';
  for (let i = 0; i < bytes.length; i += 0x8000) text += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(text);
}

/** The bytes of a Blob passed through a (de)compression stream. */
async function streamed(blob, stream) {
  return new Uint8Array(await new Response(blob.stream().pipeThrough(stream)).arrayBuffer());
}

/** This page as one offline HTML file: an offline page writes itself again from its own shell
 * and scripts; a served page fetches its files and builds it as `make dist` does. */
async function offlinePage() {
  const shell = document.getElementById('gyrokit-shell');
  if (shell) {
    const scripts = [...document.body.querySelectorAll('script')].filter((s) => s.id !== RECORD_ID).map((s) => s.outerHTML);
    return withPayload(JSON.parse(shell.textContent), scripts);
  }
  const text = async (name) => {
    const response = await fetch(name);
    if (!response.ok) throw new Error(`${name}: ${response.status} ${response.statusText}`);
    return response.text();
  };
  const main = await text('main.js');
  const files = Object.fromEntries(await Promise.all(sourceFiles(main).map(async (name) => [name, name === 'main.js' ? main : await text(name)])));
  const wasm = new Uint8Array(await (await fetch('pkg/gyrokit_bg.wasm')).arrayBuffer());
  return offlineHtml((name) => files[name], toBase64(wasm));
}

$('x-demo-file').addEventListener('click', async () => {
  const say = (text) => { $('demo-file-status').textContent = text; };
  try {
    if (source?.kind !== 'file') throw new Error('the demo record needs no demo file: its share link reproduces it (the seed is all its data)');
    if (!window.gyrokit.settings) throw new Error('analyse the record first: the demo file carries the settings of the analysis shown');
    say(`Writing the demo file of ${source.file.name}…`);
    const data = await streamed(source.file, new CompressionStream('gzip'));
    const record = { name: source.file.name, type: source.file.type, bytes: source.file.size, gzip: toBase64(data), settings: window.gyrokit.settings };
    const page = await offlinePage();
    const html = withPayload(page, [jsonScript(RECORD_ID, record)]);
    download(`${baseName()}-demo.html`, 'text/html', html);
    say(`Saved ${baseName()}-demo.html (${formatBytes(html.length)}: the page ${formatBytes(page.length)}, the record ${formatBytes(source.file.size)} compressed to ${formatBytes(data.length)}).`);
  } catch (error) {
    say(`No demo file: ${error.message}.`);
  }
});

/** The record a demo file carries, as the File it was, with its settings; null on a page
 * without one. */
async function embeddedRecord() {
  const script = document.getElementById(RECORD_ID);
  if (!script) return null;
  const record = JSON.parse(script.textContent);
  const packed = Uint8Array.from(atob(record.gzip), (c) => c.charCodeAt(0));
  const bytes = await streamed(new Blob([packed]), new DecompressionStream('gzip'));
  if (bytes.length !== record.bytes) throw new Error(`the demo file's record has ${bytes.length} bytes, not the ${record.bytes} it was saved with`);
  return { file: new File([bytes], record.name, { type: record.type }), settings: record.settings };
}

$('x-link').addEventListener('click', async () => {
  try {
    await navigator.clipboard.writeText($('share-link').href);
    showStatus('The share link is on the clipboard.');
  } catch {
    showStatus('Copy the share link below.');
  }
});

// ---- wiring -------------------------------------------------------------------------------

window.gyrokit = {
  report: null,
  settings: null,
  /** The axes the paper's method failed on, each with its error (the others' reports stand). */
  failures: {},
  /** The SVG text of each chart shown, by the id of its figure. */
  charts,
  /** Loads a File or Blob as if it had been dropped on the page. */
  load: loadFile,
};

$('file').addEventListener('change', (event) => {
  const [file] = event.target.files;
  // Cleared so that choosing the same file again (after editing it, say) loads it again.
  event.target.value = '';
  if (file) loadFile(file);
});
$('demo').addEventListener('click', () => {
  // A share link's settings that failed are not kept for the demo: the form goes back to its
  // defaults (the demo with the defaults always works).
  if (linkedFailed) {
    $('settings').reset();
    $('s-longar').value = '';
    $('s-r').value = '';
    linkedFailed = false;
  }
  loadDemo(Number($('demo-seed').value) || 0);
});
$('settings').addEventListener('submit', (event) => {
  event.preventDefault();
  // Analyse with the form as it stands: a link's settings not chosen are dropped.
  if (document.body.dataset.needs === 'link') {
    pendingLinked = null;
    $('link-check').hidden = true;
  }
  if (table) runAnalysis();
  else if (pendingLinked?.source?.name) showStatus(`Load ${pendingLinked.source.name} to analyse it: a report or link holds the settings, not the data.`);
  else showStatus('Load a record (a CSV file or the demo) to analyse it.');
});
$('s-order').addEventListener('change', syncOrderInputs);
$('s-rate').addEventListener('input', () => {
  // A rate typed in is the user's: the evidence says so, beside what the stamps gave.
  const detected = table?.sampleRate;
  const value = Number($('s-rate').value);
  $('rate-evidence').textContent = detected != null && value === detected ? rateEvidence(table, null)
    : `entered by you${detected != null ? `; the stamps give ${formatNumber(detected)} Hz` : table?.medianRate > 0 ? `; the stamps' median step gives ${formatNumber(table.medianRate)} Hz` : ''}`;
  $('use-median-rate').hidden = true;
  updateChecks();
});
$('s-timeunit').addEventListener('change', () => {
  // The rate from the stamps in the chosen unit; a rate entered by hand is replaced.
  const unit = $('s-timeunit').value;
  const rate = unit ? rateInUnit(table, unit) : null;
  $('s-rate').value = rate != null ? String(rate) : '';
  $('rate-evidence').textContent = unit ? rateFromUnitEvidence(table, unit) : rateEvidence(table, null);
  updateChecks();
});
$('use-median-rate').addEventListener('click', () => {
  if (!(table?.medianRate > 0)) return;
  $('s-rate').value = String(table.medianRate);
  $('rate-evidence').textContent = `${formatNumber(table.medianRate)} Hz from the median step of the stamps, chosen by you (the stamps have gaps or run backwards: see the warnings)`;
  $('use-median-rate').hidden = true;
  updateChecks();
});
$('s-topic').addEventListener('change', () => {
  if (source?.kind === 'file') loadFile(source.file, { topic: $('s-topic').value }, source.notRead);
});
$('s-table2').addEventListener('change', () => { if (shown) renderTable2(shown.report); });
$('s-axis').addEventListener('change', () => {
  if (!shown) return;
  showAxis($('s-axis').value, shown.settings, shown.axes, shown.used);
  showStatus(`“${$('s-axis').value}” shown.`);
});
$('paper-order').addEventListener('click', () => {
  $('s-order').value = 'fixed';
  $('s-p').value = '3';
  $('s-q').value = '1';
  syncOrderInputs();
  if (table) runAnalysis();
});
$('cancel').addEventListener('click', async () => {
  // A wasm call cannot be interrupted: the worker is replaced, and the record loaded into the
  // new one before the page says it is ready again.
  const previous = source;
  const gen = ++generation;
  let cleared = false;
  startWorker();
  $('progress').hidden = true;
  showStatus('Cancelled; loading the record into a fresh worker…');
  try {
    if (previous) {
      await coreReady;
      // With the options it was read with (a log's topic, a delimiter chosen on the page).
      const loaded = await loadInto(previous);
      if (gen !== generation) return;
      table = withLabels(loaded);
      // The results of another record must not stay under this record's summary.
      if (shown && !sameSource(shown.table, summaryOf)) {
        clearResults();
        cleared = true;
      }
    }
    if (gen !== generation) return;
    showStatus(cleared ? 'Cancelled; the results of the previous record were cleared.' : 'Cancelled.');
    setState(shown ? 'done' : 'idle');
  } catch (error) {
    if (gen !== generation) return;
    showError(`After the cancel, the record could not be loaded again: ${error.message}`);
  }
});

const drop = $('drop');
for (const type of ['dragenter', 'dragover']) {
  drop.addEventListener(type, (event) => {
    event.preventDefault();
    // While work runs the zone takes nothing (the cursor says so).
    if (document.body.dataset.state === 'working') {
      event.dataTransfer.dropEffect = 'none';
      return;
    }
    drop.classList.add('over');
  });
}
for (const type of ['dragleave', 'drop']) {
  drop.addEventListener(type, () => drop.classList.remove('over'));
}
drop.addEventListener('drop', (event) => {
  event.preventDefault();
  const [file, ...others] = event.dataTransfer.files;
  if (!file) return;
  // As the file input is disabled while work runs, a drop then starts nothing: it says so.
  if (document.body.dataset.state === 'working') {
    showStatus(`${file.name} was not loaded: work is running. Wait for it to end, or press Cancel, then drop the file again.`);
    return;
  }
  // One record at a time: the files not read are named with the one read (a sensor logger
  // writes one file per sensor), never dropped in silence.
  loadFile(file, undefined, others.map((f) => f.name));
});
// A file dropped beside the zone must not make the browser navigate away from the page.
window.addEventListener('dragover', (event) => event.preventDefault());
window.addEventListener('drop', (event) => event.preventDefault());

/** The settings in the URL hash, if any. */
function linkedSettings() {
  if (location.hash.length < 2) return null;
  try {
    return JSON.parse(decodeURIComponent(location.hash.slice(1)));
  } catch {
    return null;
  }
}

startWorker().then(
  async () => {
    // A demo file: its record, analysed with the settings it was saved with (checked against
    // the record's identity as a link's are).
    let embedded = null;
    try {
      embedded = await embeddedRecord();
    } catch (error) {
      showError(`This demo file's record could not be read: ${error.message}`);
      return;
    }
    if (embedded) {
      pendingLinked = embedded.settings;
      pendingFrom = 'demo file';
      showStatus(`This demo file holds ${embedded.file.name} (${formatBytes(embedded.file.size)}): analysing it with the settings it was saved with.`);
      loadFile(embedded.file);
      return;
    }
    const linked = linkedSettings();
    if (linked?.source?.kind === 'demo') {
      $('demo-seed').value = String(linked.source.seed);
      loadDemo(linked.source.seed, linked);
    } else if (linked && document.body.dataset.state === 'idle') {
      const file = linked.source ?? {};
      const identity = [Number.isFinite(file.bytes) ? formatBytes(file.bytes) : null,
        typeof file.sha256 === 'string' ? `SHA-256 ${short(file.sha256)}…` : null].filter(Boolean).join(', ');
      showStatus(`Ready: load ${file.name ?? 'the record'}${identity ? ` (${identity})` : ''} to reproduce the linked analysis. `
        + 'The link carries the settings and the identity of the file, not its data; another file is checked against it before anything is applied.');
      pendingLinked = linked;
      pendingFrom = 'share link';
    } else if (document.body.dataset.state === 'idle') {
      showStatus('Ready: choose or drop a CSV file, or use the demo record.');
    }
  },
  (error) => showError(error.message),
);
