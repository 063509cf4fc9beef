// An in-memory mock of `plavis serve` (the HTTP API of docs/EXPERIMENT.md), for developing the
// participant page and for its browser test. Node's http module only.
//
//   node tests/browser/mock-server.js EXPERIMENT_DIR [--port 8080] [--host 127.0.0.1]
//
// EXPERIMENT_DIR holds experiment.json and the stimulus set it names (manifest.json with
// "files" rows: file, id, condition, container, vowel, audio_consonant, video_consonant, snr_db).
// Nothing is written to disk: a restart forgets every participant. Beyond the contract, the mock
// has test hooks under /__mock/ (fail the next requests to a path, read the events it received,
// count the response POSTs) — the real server has none of them.
'use strict';

const crypto = require('crypto');
const fs = require('fs');
const http = require('http');
const path = require('path');

const kMaxBodyBytes = 16 * 1024;  // contract: 413 above 16 KiB
const kWebDir = path.resolve(__dirname, '..', '..', 'experiment', 'web');
const kMime = {
  '.html': 'text/html; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.json': 'application/json; charset=utf-8',
  '.mp4': 'video/mp4',
  '.webm': 'video/webm',
  '.wav': 'audio/wav',
  '.png': 'image/png',
};
const kExportColumns = [
  'participant',
  'session',
  'block',
  'trial',
  'condition',
  'stimulus',
  'vowel',
  'audio_consonant',
  'video_consonant',
  'snr_db',
  'response',
  'correct',
  'rt_ms',
  'practice',
  'presented_at',
  'answered_at',
  'rt_first_frame_ms',
];

class ApiError extends Error {
  constructor(status, message) {
    super(message);
    this.status = status;
  }
}

// mulberry32: a small seeded generator; the mock's plans need to be reproducible, not to match
// the C++ server's draws (the page never assumes an order).
function rng(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

function shuffle(items, random) {
  for (let i = items.length - 1; i > 0; --i) {
    const j = Math.floor(random() * (i + 1));
    [items[i], items[j]] = [items[j], items[i]];
  }
  return items;
}

// Moves an item equal to its predecessor to the first later place where it breaks no pair.
function avoidConsecutive(items, key) {
  for (let i = 1; i < items.length; ++i) {
    if (key(items[i]) !== key(items[i - 1])) continue;
    for (let j = i + 1; j < items.length; ++j) {
      const fitsAtI = key(items[j]) !== key(items[i - 1]) &&
          (i + 1 >= items.length || key(items[j]) !== key(items[i + 1]));
      if (fitsAtI) {
        [items[i], items[j]] = [items[j], items[i]];
        break;
      }
    }
  }
  return items;
}

// The session orders of experiment/design (SessionOrderFor), for participant `index` (0-based
// here, participant k = index + 1 there): the same orders as the C++ server, so that a page
// developed on the mock meets the sessions in the order `plavis serve` gives.
const kOrders = ['fixed', 'latin_square', 'williams', 'permutations'];

// Williams (1949): row i of the first square is (f_j + i) mod n with f = 0, 1, n − 1, 2, n − 2,
// …; for an odd n the mirror image of each row follows.
function williamsOrders(n) {
  const first = [];
  for (let j = 0, low = 1, high = n - 1; j < n; ++j) {
    first.push(j === 0 ? 0 : j % 2 === 1 ? low++ : high--);
  }
  const rows = [];
  for (let i = 0; i < n; ++i) rows.push(first.map((f) => (f + i) % n));
  if (n % 2 === 1) {
    for (let i = 0; i < n; ++i) rows.push(rows[i].slice().reverse());
  }
  return rows;
}

// The r-th permutation of 0 … n − 1 in lexicographic order (the factorial number system).
function nthPermutation(n, r) {
  const left = [...Array(n).keys()];
  const factorial = (k) => (k <= 1 ? 1 : k * factorial(k - 1));
  const order = [];
  for (let k = n - 1; k >= 0; --k) {
    const f = factorial(k);
    order.push(left.splice(Math.floor(r / f), 1)[0]);
    r %= f;
  }
  return order;
}

function sessionOrder(order, n, index) {
  const identity = [...Array(n).keys()];
  switch (order || 'fixed') {
    case 'fixed':
      return identity;
    case 'latin_square':
      return identity.map((k) => (k + index) % n);
    case 'williams': {
      const rows = williamsOrders(n);
      return rows[index % rows.length];
    }
    case 'permutations': {
      let count = 1;
      for (let k = 2; k <= n; ++k) count *= k;
      return nthPermutation(n, index % count);
    }
  }
  throw new Error(`order "${order}": expected one of ${kOrders.join(', ')}`);
}

// A session's conditions, as experiment/design reads them: "conditions", else "condition",
// else the session's name.
const conditionsOf = (session) => session.conditions || [session.condition || session.name];

function loadExperiment(experimentDir) {
  const designPath = path.join(experimentDir, 'experiment.json');
  const design = JSON.parse(fs.readFileSync(designPath, 'utf8'));
  const setDir = path.resolve(experimentDir, design.stimulus_set);
  const manifest = JSON.parse(fs.readFileSync(path.join(setDir, 'manifest.json'), 'utf8'));
  const container = design.container || 'mp4';
  const files = manifest.files.filter((f) => (f.container || 'mp4') === container);
  if (design.order !== undefined && !kOrders.includes(design.order)) {
    throw new Error(`${designPath}: 'order': expected one of ${kOrders.join(', ')}`);
  }
  for (const session of design.sessions) {
    for (const condition of conditionsOf(session)) {
      if (!files.some((f) => f.condition === condition)) {
        throw new Error(
            `${designPath}: session "${session.name}": no stimulus of condition ` +
            `"${condition}" in ${setDir}/manifest.json`);
      }
    }
  }
  const strings = {};
  for (const name of fs.readdirSync(path.join(kWebDir, 'strings'))) {
    if (!name.endsWith('.json')) continue;
    const language = name.slice(0, -5);
    strings[language] = JSON.parse(fs.readFileSync(path.join(kWebDir, 'strings', name), 'utf8'));
    Object.assign(strings[language], (design.strings || {})[language] || {});
  }
  return {design, setDir, files, strings};
}

function makePlan(experiment, index) {
  const {design, files} = experiment;
  const random = rng(((design.seed || 0) ^ Math.imul(index + 1, 0x9e3779b1)) >>> 0);
  const sessions = sessionOrder(design.order, design.sessions.length, index)
                       .map((i) => ({session: design.sessions[i], index: i}));
  const plan = [];
  for (const [rank, {session, index: sessionIndex}] of sessions.entries()) {
    const pool = files.filter((f) => conditionsOf(session).includes(f.condition));
    const practice = [];
    for (let i = 0; i < (session.practice || 0); ++i) {
      practice.push(pool[Math.floor(random() * pool.length)]);
    }
    let main = shuffle(pool.slice(), random);
    if (design.no_repeat_consecutive) main = avoidConsecutive(main, (f) => f.id);
    [...practice, ...main].forEach((file, trial) => {
      plan.push({session, sessionIndex, rank, trial, practice: trial < practice.length, file});
    });
  }
  return plan;
}

function startMockServer(options) {
  const experiment = loadExperiment(options.experimentDir);
  const {design} = experiment;
  const labels = new Set(design.responses.map((r) => r.label));
  // As experiment/design: a button without a text of its own shows its label.
  const buttons =
      design.responses.map((r) => ({label: r.label, key: r.key, text: r.text || r.label}));
  const adminToken = options.adminToken || crypto.randomBytes(16).toString('hex');
  const participants = new Map();  // token → participant
  const byKey = new Map();  // idempotency_key → participant (as plavis serve, EXPERIMENT-PAGE.md)
  const byId = new Map();
  const events = [];
  const failures = [];  // [{method, path, status, remaining}]
  const counters = {response_posts: 0, stored: 0, duplicates: 0};

  const stimulusUrl = (file) => '/stimuli/' + file.split('/').map(encodeURIComponent).join('/');
  const progressOf = (p) => ({done: p.answers.size, total: p.plan.length});
  const firstUnanswered = (p) =>
      p.plan.findIndex((t) => !p.answers.has(t.session.name + '/' + t.trial));

  function publicParticipant(p) {
    return {participant: p.id, token: p.token, language: p.language, responses: buttons};
  }

  function createParticipant(language) {
    const index = participants.size;
    const token = crypto.randomBytes(16).toString('hex');
    const p = {
      id: 'p' + String(index + 1).padStart(4, '0'),
      index,
      token,
      language,
      plan: makePlan(experiment, index),
      answers: new Map(),
    };
    participants.set(token, p);
    byId.set(p.id, p);
    return p;
  }

  function nextTrial(p) {
    const at = firstUnanswered(p);
    const progress = progressOf(p);
    if (at < 0) return {done: true, progress};
    const t = p.plan[at];
    const strings = experiment.strings[p.language] || experiment.strings[design.language];
    const sessionStart = t.trial === 0 ? {
      instructions: strings[t.session.instructions] || t.session.instructions || '',
      pre_video: t.session.pre_video ? stimulusUrl(t.session.pre_video) : null,
      warning: t.session.warning ? strings[t.session.warning] || t.session.warning : null,
    } :
                                         null;
    const every = design.break_every || 0;
    return {
      done: false,
      session: t.session.name,
      session_index: t.rank,  // the session's rank in this participant's order
      sessions: design.sessions.length,
      trial: t.trial,
      practice: t.practice,
      stimulus: t.file.file,
      stimulus_url: stimulusUrl(t.file.file),
      preload: p.plan.slice(at + 1, at + 4).map((u) => stimulusUrl(u.file.file)),
      session_start: sessionStart,
      break: every > 0 && t.trial > 0 && t.trial % every === 0,
      progress: Object.assign(progress, {session: t.session.name}),
    };
  }

  function storeResponse(p, body) {
    if (typeof body !== 'object' || body === null || Array.isArray(body)) {
      throw new ApiError(400, 'the body must be a JSON object');
    }
    for (const [field, type] of [
             ['session', 'string'], ['trial', 'number'], ['response', 'string'],
             ['rt_ms', 'number']]) {
      if (typeof body[field] !== type) {
        throw new ApiError(400, `field "${field}": expected a ${type}`);
      }
    }
    const t = p.plan.find((u) => u.session.name === body.session && u.trial === body.trial);
    if (!t) throw new ApiError(400, `unknown trial ${body.session}/${body.trial}`);
    if (!labels.has(body.response)) {
      throw new ApiError(400, `response "${body.response}" is not a button label`);
    }
    const key = body.session + '/' + body.trial;
    const previous = p.answers.get(key);
    if (previous) {
      if (previous.response !== body.response) {
        throw new ApiError(409, `trial ${key} was answered "${previous.response}" already`);
      }
      ++counters.duplicates;
      return {stored: true, duplicate: true};
    }
    const current = p.plan[firstUnanswered(p)];
    if (current !== t) {
      throw new ApiError(
          400,
          `trial ${key} is not the current trial ` +
              `(${current.session.name}/${current.trial})`);
    }
    p.answers.set(key, Object.assign({}, body, {received_at: new Date().toISOString(), plan: t}));
    ++counters.stored;
    return {stored: true, duplicate: false};
  }

  function exportTsv() {
    const rows = [kExportColumns.join('\t')];
    for (const p of participants.values()) {
      for (const t of p.plan) {
        const a = p.answers.get(t.session.name + '/' + t.trial);
        if (!a) continue;
        const f = t.file;
        const values = {
          participant: p.id,
          session: t.session.name,
          block: t.rank,  // one block per session (the mock knows no "blocks")
          trial: t.trial,
          condition: f.condition,
          stimulus: f.id,
          vowel: f.vowel,
          audio_consonant: f.audio_consonant,
          video_consonant: f.video_consonant,
          snr_db: f.snr_db,
          response: a.response,
          correct: a.response === f.audio_consonant ? 1 : 0,
          rt_ms: a.rt_ms,
          practice: t.practice ? 1 : 0,
          presented_at: a.presented_at,
          answered_at: a.answered_at,
          rt_first_frame_ms: a.rt_first_frame_ms,
        };
        rows.push(
            kExportColumns
                .map(
                    (c) => (values[c] === undefined || values[c] === null ? '' : String(values[c])))
                .join('\t'));
      }
    }
    return rows.join('\n') + '\n';
  }

  function sendJson(res, status, value) {
    const body = JSON.stringify(value);
    res.writeHead(status, {
      'Content-Type': 'application/json; charset=utf-8',
      'Content-Length': Buffer.byteLength(body),
      'Cache-Control': 'no-store'
    });
    res.end(body);
  }

  // Serves a file under `root` (never outside it), with HTTP Range.
  function sendFile(req, res, root, relative) {
    let decoded;
    try {
      decoded = decodeURIComponent(relative);
    } catch (e) {
      throw new ApiError(400, 'malformed path');
    }
    const full = path.resolve(root, decoded);
    if (full !== root && !full.startsWith(root + path.sep)) {
      throw new ApiError(404, 'no such file');
    }
    let stat;
    try {
      stat = fs.statSync(full);
    } catch (e) {
      throw new ApiError(404, 'no such file: ' + relative);
    }
    if (!stat.isFile()) throw new ApiError(404, 'no such file: ' + relative);
    const type = kMime[path.extname(full).toLowerCase()] || 'application/octet-stream';
    const headers = {'Content-Type': type, 'Accept-Ranges': 'bytes'};
    const range = /^bytes=(\d*)-(\d*)$/.exec(req.headers.range || '');
    if (req.headers.range && range) {
      let start = range[1] === '' ? stat.size - Number(range[2]) : Number(range[1]);
      let end = range[1] === '' || range[2] === '' ? stat.size - 1 : Number(range[2]);
      end = Math.min(end, stat.size - 1);
      if (start < 0) start = 0;
      if (start > end) {
        res.writeHead(416, {'Content-Range': `bytes */${stat.size}`});
        res.end();
        return;
      }
      res.writeHead(206, Object.assign(headers, {
        'Content-Range': `bytes ${start}-${end}/${stat.size}`,
        'Content-Length': end - start + 1
      }));
      if (req.method === 'HEAD') return res.end();
      fs.createReadStream(full, {start, end}).pipe(res);
      return;
    }
    res.writeHead(200, Object.assign(headers, {'Content-Length': stat.size}));
    if (req.method === 'HEAD') return res.end();
    fs.createReadStream(full).pipe(res);
  }

  function bearer(req) {
    const m = /^Bearer\s+(\S+)$/.exec(req.headers.authorization || '');
    return m ? m[1] : null;
  }

  function participantOf(req) {
    const p = participants.get(bearer(req) || '');
    if (!p) throw new ApiError(401, 'missing or unknown participant token');
    return p;
  }

  function parseJson(raw) {
    try {
      return JSON.parse(raw);
    } catch (e) {
      throw new ApiError(400, 'malformed JSON: ' + e.message);
    }
  }

  async function handle(req, res, raw) {
    const url = new URL(req.url, 'http://localhost');
    const route = req.method + ' ' + url.pathname;

    // Test hooks (mock only).
    if (route === 'POST /__mock/fail') {
      const body = parseJson(raw);
      failures.push({
        method: body.method || 'POST',
        path: body.path,
        status: body.status || 503,
        remaining: body.times || 1
      });
      return sendJson(res, 200, {ok: true});
    }
    if (route === 'GET /__mock/events') return sendJson(res, 200, events);
    if (route === 'GET /__mock/counters') return sendJson(res, 200, counters);

    const failure =
        failures.find((f) => f.remaining > 0 && f.method === req.method && f.path === url.pathname);
    if (failure) {
      --failure.remaining;
      return sendJson(res, failure.status, {error: 'mock: injected failure'});
    }

    const isGet = req.method === 'GET' || req.method === 'HEAD';
    if (isGet && (url.pathname === '/' || url.pathname === '/index.html')) {
      return sendFile(req, res, kWebDir, 'index.html');
    }
    if (isGet && url.pathname.startsWith('/static/')) {
      return sendFile(req, res, kWebDir, url.pathname.slice('/static/'.length));
    }
    if (isGet && url.pathname.startsWith('/stimuli/')) {
      return sendFile(req, res, experiment.setDir, url.pathname.slice('/stimuli/'.length));
    }

    switch (route) {
      case 'GET /api/design':
        return sendJson(res, 200, {
          name: design.name,
          language: design.language,
          languages: Object.keys(experiment.strings),
          responses: buttons,
          break_every: design.break_every || 0,
          sessions: design.sessions.map((x) => x.name),
        });
      case 'GET /api/strings': {
        const language = url.searchParams.get('language') || design.language;
        const strings = experiment.strings[language];
        if (!strings) throw new ApiError(404, `no strings for language "${language}"`);
        return sendJson(res, 200, strings);
      }
      case 'POST /api/participants': {
        const body = parseJson(raw || '{}');
        const language = body.language || design.language;
        if (!experiment.strings[language]) {
          throw new ApiError(
              400,
              `language "${language}": expected one of ` +
                  Object.keys(experiment.strings).join(', '));
        }
        const key = typeof body.idempotency_key === 'string' ? body.idempotency_key : '';
        if (key && !/^[A-Za-z0-9_-]{16,64}$/.test(key)) {
          throw new ApiError(400, "'idempotency_key': expected 16 to 64 letters, digits, - or _");
        }
        const existing = key ? byKey.get(key) : undefined;
        if (existing) {
          if (existing.language !== language) {
            throw new ApiError(409, "'idempotency_key': already used with another language");
          }
          return sendJson(res, 200, publicParticipant(existing));
        }
        const created = createParticipant(language);
        if (key) byKey.set(key, created);
        return sendJson(res, 201, publicParticipant(created));
      }
      case 'POST /api/resume': {
        const body = parseJson(raw);
        const p = participants.get(typeof body.token === 'string' ? body.token : '');
        if (!p) throw new ApiError(401, 'unknown token');
        return sendJson(res, 200, Object.assign(publicParticipant(p), {progress: progressOf(p)}));
      }
      case 'GET /api/next':
        return sendJson(res, 200, nextTrial(participantOf(req)));
      case 'POST /api/responses': {
        const p = participantOf(req);
        ++counters.response_posts;
        return sendJson(res, 200, storeResponse(p, parseJson(raw)));
      }
      case 'GET /api/progress': {
        const p = participantOf(req);
        const at = firstUnanswered(p);
        return sendJson(
            res, 200,
            Object.assign(progressOf(p), {session: at < 0 ? null : p.plan[at].session.name}));
      }
      case 'POST /api/events': {
        const p = participantOf(req);
        const body = parseJson(raw);
        events.push(
            Object.assign({participant: p.id, received_at: new Date().toISOString()}, body));
        res.writeHead(204);
        return res.end();
      }
      case 'GET /api/admin/status':
      case 'GET /api/admin/export': {
        if (bearer(req) !== adminToken) throw new ApiError(401, 'missing or wrong admin token');
        if (url.pathname.endsWith('export')) {
          const body = exportTsv();
          res.writeHead(200, {'Content-Type': 'text/tab-separated-values; charset=utf-8'});
          return res.end(body);
        }
        const per = [...participants.values()].map(
            (p) => Object.assign({participant: p.id}, progressOf(p)));
        return sendJson(res, 200, {
          participants: participants.size,
          responses: per.reduce((n, x) => n + x.done, 0),
          per_participant: per,
        });
      }
      default:
        throw new ApiError(404, `no route ${req.method} ${url.pathname}`);
    }
  }

  const server = http.createServer((req, res) => {
    const chunks = [];
    let size = 0;
    let tooLarge = false;
    req.on('data', (chunk) => {
      size += chunk.length;
      if (size > kMaxBodyBytes)
        tooLarge = true;
      else
        chunks.push(chunk);
    });
    req.on('end', () => {
      if (tooLarge) return sendJson(res, 413, {error: `body over ${kMaxBodyBytes} bytes`});
      Promise.resolve()
          .then(() => handle(req, res, Buffer.concat(chunks).toString('utf8')))
          .catch((error) => {
            const status = error instanceof ApiError ? error.status : 500;
            if (!res.headersSent)
              sendJson(res, status, {error: error.message});
            else
              res.end();
          });
    });
  });

  return new Promise((resolve, reject) => {
    server.once('error', reject);
    server.listen(options.port || 0, options.host || '127.0.0.1', () => {
      const address = server.address();
      resolve({
        url: `http://${address.address}:${address.port}`,
        adminToken,
        close: () => new Promise((done) => {
          server.closeAllConnections();
          server.close(done);
        }),
      });
    });
  });
}

module.exports = {startMockServer, sessionOrder};

if (require.main === module) {
  const args = process.argv.slice(2);
  const option = (name, fallback) => {
    const i = args.indexOf(name);
    return i >= 0 ? args[i + 1] : fallback;
  };
  const experimentDir =
      args.find((a, i) => !a.startsWith('--') && !['--port', '--host'].includes(args[i - 1]));
  if (!experimentDir) {
    process.stderr.write('usage: node mock-server.js EXPERIMENT_DIR [--port 8080] [--host H]\n');
    process.exit(2);
  }
  startMockServer({
    experimentDir: path.resolve(experimentDir),
    port: Number(option('--port', 8080)),
    host: option('--host', '127.0.0.1')
  })
      .then((s) => {
        process.stderr.write(`mock plavis serve on ${s.url}\nadmin token: ${s.adminToken}\n`);
      })
      .catch((error) => {
        process.stderr.write('mock-server: ' + error.message + '\n');
        process.exit(1);
      });
}
