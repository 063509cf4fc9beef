// Contract checks of the HTTP API without a browser (docs/EXPERIMENT.md, "HTTP API"): run against
// the mock by default, so that the mock the page is developed on keeps to the contract, and against
// `plavis serve` with PLAVIS_SERVER_URL / PLAVIS_ADMIN_TOKEN (on a fresh folder made by
// make-experiment.js), so that the server answers what the page expects.
//
//   node tests/browser/api.test.js
'use strict';

const assert = require('assert/strict');
const fs = require('fs');
const os = require('os');
const path = require('path');
const {makeExperiment} = require('./make-experiment');
const {startMockServer} = require('./mock-server');

const kRoot = path.resolve(__dirname, '..', '..');

async function main() {
  const temp = fs.mkdtempSync(path.join(os.tmpdir(), 'plavis-api-'));
  let server = null;
  let baseUrl = process.env.PLAVIS_SERVER_URL;
  let adminToken = process.env.PLAVIS_ADMIN_TOKEN;
  const {design} = makeExperiment(temp);
  if (!baseUrl) {
    server = await startMockServer({experimentDir: temp});
    baseUrl = server.url;
    adminToken = server.adminToken;
  }
  const call = async (method, route, {token, body, raw, headers} = {}) => {
    const response = await fetch(baseUrl + route, {
      method,
      headers: Object.assign(
          {}, token ? {Authorization: 'Bearer ' + token} : {},
          body !== undefined || raw !== undefined ? {'Content-Type': 'application/json'} : {},
          headers || {}),
      body: raw !== undefined ? raw :
          body === undefined  ? undefined :
                                JSON.stringify(body),
    });
    const bytes = Buffer.from(await response.arrayBuffer());
    const type = response.headers.get('content-type') || '';
    return {
      status: response.status,
      headers: response.headers,
      bytes,
      json: type.startsWith('application/json') ? JSON.parse(bytes.toString('utf8')) : null,
    };
  };
  // Every error body is JSON {"error": "clear message"} (contract).
  const expectError = (answer, status, what) => {
    assert.equal(answer.status, status, what);
    assert.equal(typeof answer.json.error, 'string', what);
    assert.ok(answer.json.error.length > 0, what);
  };
  let checks = 0;
  const check = async (what, fn) => {
    await fn();
    ++checks;
  };

  try {
    const a = await call('POST', '/api/participants', {body: {language: 'fr'}});
    const b = await call('POST', '/api/participants', {body: {language: 'en'}});
    await check('create', async () => {
      assert.equal(a.status, 201);
      assert.match(a.json.token, /^[0-9a-f]{32}$/);
      assert.notEqual(a.json.token, b.json.token);
      assert.notEqual(a.json.participant, b.json.participant);
      assert.equal(b.json.language, 'en');
    });
    const tokenA = a.json.token;
    const tokenB = b.json.token;

    await check('tokens', async () => {
      expectError(await call('GET', '/api/next'), 401, 'no token');
      expectError(await call('GET', '/api/next', {token: '0'.repeat(32)}), 401, 'wrong token');
      expectError(
          await call('POST', '/api/resume', {body: {token: 'f'.repeat(32)}}), 401,
          'resume with an unknown token');
      const resumed = await call('POST', '/api/resume', {body: {token: tokenA}});
      assert.equal(resumed.status, 200);
      assert.equal(resumed.json.participant, a.json.participant);
      assert.deepEqual(resumed.json.progress, {done: 0, total: 6});
    });

    const next = (await call('GET', '/api/next', {token: tokenA})).json;
    await check('next', async () => {
      // First trial: session nil (fixed order), trial 0, practice, its session_start.
      assert.deepEqual(
          [next.done, next.session, next.trial, next.practice], [false, 'nil', 0, true]);
      assert.equal(
          next.session_start.instructions,
          JSON.parse(fs.readFileSync(path.join(kRoot, 'experiment/web/strings/fr.json')))
              .instructions_nil);
      assert.equal(next.stimulus_url, '/stimuli/' + next.stimulus);
      assert.equal(next.preload.length, 3);
      assert.deepEqual(next.progress.done, 0);
      assert.deepEqual(next.progress.total, 6);
    });

    const good = {
      session: next.session,
      trial: next.trial,
      response: 'b',
      rt_ms: 512.5,
      rt_first_frame_ms: 1032.5,
      presented_at: '2026-12-13T16:40:00.000Z',
      answered_at: '2026-12-13T16:40:01.032Z',
    };
    await check('bad responses store nothing', async () => {
      expectError(
          await call('POST', '/api/responses', {token: tokenA, raw: '{"session": '}), 400,
          'malformed JSON');
      expectError(
          await call(
              'POST', '/api/responses',
              {token: tokenA, body: Object.assign({}, good, {response: 'x'})}),
          400, 'not a button label');
      expectError(
          await call(
              'POST', '/api/responses',
              {token: tokenA, body: Object.assign({}, good, {trial: 99})}),
          400, 'unknown trial');
      expectError(
          await call(
              'POST', '/api/responses',
              {token: tokenA, body: Object.assign({}, good, {session: 'natural'})}),
          400, 'unknown session');
      expectError(
          await call(
              'POST', '/api/responses', {token: tokenA, body: Object.assign({}, good, {trial: 1})}),
          400, 'not the current trial');
      expectError(
          await call('POST', '/api/responses', {token: tokenA, raw: 'x'.repeat(17 * 1024)}), 413,
          'body over 16 KiB');
      expectError(await call('POST', '/api/responses', {body: good}), 401, 'no token');
      const progress = await call('GET', '/api/progress', {token: tokenA});
      assert.equal(progress.json.done, 0);
    });

    await check('idempotent store', async () => {
      const first = await call('POST', '/api/responses', {token: tokenA, body: good});
      assert.equal(first.status, 200);
      assert.deepEqual(first.json, {stored: true, duplicate: false});
      const again = await call('POST', '/api/responses', {token: tokenA, body: good});
      assert.deepEqual(again.json, {stored: true, duplicate: true});
      expectError(
          await call(
              'POST', '/api/responses',
              {token: tokenA, body: Object.assign({}, good, {response: 'd'})}),
          409, 'answered otherwise already');
      const after = (await call('GET', '/api/next', {token: tokenA})).json;
      assert.deepEqual([after.session, after.trial, after.progress.done], ['nil', 1, 1]);
    });

    await check('participants are separate', async () => {
      // B answering "its" nil/0 touches neither A's row nor A's progress.
      const answered = await call(
          'POST', '/api/responses',
          {token: tokenB, body: Object.assign({}, good, {response: 'g'})});
      assert.deepEqual(answered.json, {stored: true, duplicate: false});
      assert.equal((await call('GET', '/api/progress', {token: tokenA})).json.done, 1);
      expectError(
          await call('GET', '/api/admin/export', {token: tokenA}), 401,
          'a participant token is not the admin token');
      expectError(await call('GET', '/api/admin/status'), 401, 'no admin token');
      const exported = await call('GET', '/api/admin/export', {token: adminToken});
      assert.equal(exported.status, 200);
      const lines = exported.bytes.toString('utf8').trim().split('\n');
      const columns = lines[0].split('\t');
      assert.deepEqual(columns.slice(0, 16), [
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
      ]);
      assert.ok(columns.includes('rt_first_frame_ms'));
      const rows = lines.slice(1).map(
          (line) => Object.fromEntries(line.split('\t').map((v, i) => [columns[i], v])));
      const byParticipant = Object.fromEntries(rows.map((r) => [r.participant, r]));
      assert.equal(rows.length, 2);
      assert.equal(byParticipant[a.json.participant].response, 'b');
      assert.equal(byParticipant[b.json.participant].response, 'g');
      assert.equal(byParticipant[a.json.participant].rt_ms, '512.5');
      assert.equal(byParticipant[a.json.participant].presented_at, good.presented_at);
    });

    await check('stimuli', async () => {
      const file = path.join(temp, 'stimuli', next.stimulus);
      const onDisk = fs.readFileSync(file);
      const whole = await call('GET', next.stimulus_url);
      assert.equal(whole.status, 200);
      assert.equal(whole.headers.get('content-type'), 'video/mp4');
      assert.ok(whole.bytes.equals(onDisk));
      const part = await call('GET', next.stimulus_url, {headers: {Range: 'bytes=100-199'}});
      assert.equal(part.status, 206);
      assert.equal(part.headers.get('content-range'), `bytes 100-199/${onDisk.length}`);
      assert.ok(part.bytes.equals(onDisk.subarray(100, 200)));
      for (const escape
               of ['/stimuli/..%2Fexperiment.json', '/stimuli/%2e%2e/experiment.json',
                   '/stimuli/nil/..%2F..%2Fexperiment.json']) {
        const answer = await call('GET', escape);
        assert.ok(answer.status === 404 || answer.status === 403, `${escape}: ${answer.status}`);
        assert.ok(!answer.bytes.toString('utf8').includes('"sessions"'), escape);
      }
    });

    await check('page, strings, design', async () => {
      const page = await call('GET', '/');
      assert.equal(page.status, 200);
      assert.ok(page.bytes.equals(fs.readFileSync(path.join(kRoot, 'experiment/web/index.html'))));
      const app = await call('GET', '/static/app.js');
      assert.ok(app.bytes.equals(fs.readFileSync(path.join(kRoot, 'experiment/web/app.js'))));
      for (const language of ['fr', 'en']) {
        const shipped = JSON.parse(
            fs.readFileSync(path.join(kRoot, `experiment/web/strings/${language}.json`), 'utf8'));
        const served = await call('GET', '/api/strings?language=' + language);
        assert.deepEqual(served.json, shipped, `strings ${language}`);
      }
      const served = await call('GET', '/api/design');
      assert.deepEqual(served.json.responses, design.responses);
      assert.equal(served.json.language, 'fr');
      assert.deepEqual(served.json.languages.slice().sort(), ['en', 'fr']);
    });

    await check('events', async () => {
      const answer = await call(
          'POST', '/api/events',
          {token: tokenA, body: {kind: 'stall', detail: 'x', at: '2026-12-13T16:40:00.000Z'}});
      assert.equal(answer.status, 204);
      expectError(await call('POST', '/api/events', {body: {kind: 'stall'}}), 401, 'no token');
    });
    process.stderr.write(`ok: ${checks} groups of API checks against ${baseUrl}\n`);
  } finally {
    if (server) await server.close();
    fs.rmSync(temp, {recursive: true, force: true});
  }
}

main().catch((error) => {
  process.stderr.write('FAIL: ' + (error.stack || error) + '\n');
  process.exit(1);
});
