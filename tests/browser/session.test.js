// Browser test of the participant page (docs/EXPERIMENT-PAGE.md, "Tests"): Debian's
// chromium, headless, driven by playwright-core, clicks a 2-session design through end to end.
//
//   cd tests/browser && npm install && node session.test.js
//
// By default it makes the experiment (make-experiment.js) in a temporary folder and starts the
// in-memory mock (mock-server.js). Against the real server:
//   node make-experiment.js DIR && plavis serve DIR --port 8080    (note the admin token)
//   PLAVIS_SERVER_URL=http://127.0.0.1:8080 PLAVIS_ADMIN_TOKEN=... node session.test.js
// Every check goes through the contract (admin export, the page's own requests); only the
// mock's extra counters are skipped against a real server.
'use strict';

const assert = require('assert/strict');
const fs = require('fs');
const os = require('os');
const path = require('path');
const {chromium} = require('playwright-core');
const {makeExperiment} = require('./make-experiment');
const {startMockServer} = require('./mock-server');

const kRoot = path.resolve(__dirname, '..', '..');
const kStrings = {
  fr: JSON.parse(fs.readFileSync(path.join(kRoot, 'experiment/web/strings/fr.json'), 'utf8')),
  en: JSON.parse(fs.readFileSync(path.join(kRoot, 'experiment/web/strings/en.json'), 'utf8')),
};
// docs/img/experiment-page.png when run by hand; ctest writes it into the build folder.
const kScreenshot =
    process.env.PLAVIS_SCREENSHOT || path.join(kRoot, 'docs', 'img', 'experiment-page.png');
const kChromium = process.env.PLAVIS_CHROMIUM || '/usr/bin/chromium';
const kThinkMs = 300;    // the test waits this long after the buttons are enabled
// rt_ms against the test's own clock of the same answer (kRtProbe): both are performance.now()
// times in the page. The probe takes the answering event's own timeStamp, as the page does, and
// the enabling when its MutationObserver runs, right after the page's enabling task (at whose
// end the page takes its time), so the two agree within the time of a microtask; the margin is
// for a loaded machine.
const kRtProbeLagMs = 60;
// The playback as the probe saw it ('playing' to 'ended' of the trial's video) bounds
// rt_first_frame_ms - rt_ms from above: a loaded machine plays the 0.5 s stimulus slower.
const kPlaybackSlackMs = 250;
const kTrialTimeoutMs = 15000;
const kStallMs = 2300;  // a simulated stall, longer than the page's 2 s report threshold

// The test's own clock of every answer, independent of app.js's rt_ms (an init script of each
// browser context): when #responses stops being aria-disabled (a MutationObserver, whose
// callback runs right after the task that enabled the buttons) and the timeStamp of the last
// click or keydown that reached the window before it was disabled again (a capturing listener,
// which runs before the page's own handlers). window.__rtProbe maps "session/trial" to their
// difference in ms; window.__playback to the first 'playing' and the 'ended' of its video.
function kRtProbe() {
  window.__rtProbe = {};
  window.__playback = {};
  let enabledAt = null;
  let lastEventAt = null;
  const trialKey = () => {
    const app = document.getElementById('app');
    return app.dataset.session + '/' + app.dataset.trial;
  };
  for (const type of ['click', 'keydown']) {
    window.addEventListener(type, (event) => { lastEventAt = event.timeStamp; }, true);
  }
  for (const type of ['playing', 'ended']) {  // media events do not bubble; capture sees them
    window.addEventListener(type, (event) => {
      const playback = window.__playback[trialKey()] ??= {};
      playback[type] ??= event.timeStamp;
    }, true);
  }
  const watch = () => {
    const responses = document.getElementById('responses');
    new MutationObserver(() => {
      const key = trialKey();
      if (responses.getAttribute('aria-disabled') === 'false') {
        if (enabledAt === null) enabledAt = performance.now();
      } else if (enabledAt !== null) {
        if (lastEventAt !== null && lastEventAt >= enabledAt && !(key in window.__rtProbe)) {
          window.__rtProbe[key] = lastEventAt - enabledAt;
        }
        enabledAt = null;
      }
    }).observe(responses, {attributes: true, attributeFilter: ['aria-disabled']});
  };
  if (document.readyState === 'loading') {
    document.addEventListener('DOMContentLoaded', watch);
  } else {
    watch();
  }
}

function log(message) {
  process.stderr.write(message + '\n');
}

// Follows the page to its next answerable trial, pressing "continue" on instruction, pre-video
// and break screens on the way. Returns what was passed and the trial shown.
async function advance(page) {
  const passed = [];
  for (;;) {
    const handle = await page.waitForFunction(() => {
      const app = document.getElementById('app');
      if (app.dataset.screen === 'done') return 'done';
      if (app.dataset.screen === 'trial' && app.dataset.answerable === 'true') return 'trial';
      if (app.dataset.screen === 'message' && !document.getElementById('message-continue').hidden)
        return 'message';
      if (!document.getElementById('pre-video-continue').hidden) return 'pre_video';
      return false;
    }, null, {timeout: kTrialTimeoutMs, polling: 20});
    const what = await handle.jsonValue();
    if (what === 'done') return {passed, done: true};
    if (what === 'message') {
      passed.push({
        kind: 'message',
        title: await page.textContent('#message-title'),
        text: await page.textContent('#message-text'),
        warning: await page.textContent('#message-warning'),
        focused: await page.evaluate(() => document.activeElement.id)
      });
      await page.click('#message-continue');
      await page.waitForFunction(
          () => document.getElementById('app').dataset.screen !== 'message' ||
              document.getElementById('message-continue').hidden,
          null, {timeout: kTrialTimeoutMs});
      continue;
    }
    if (what === 'pre_video') {
      passed.push({
        kind: 'pre_video',
        ended: await page.evaluate(() => document.getElementById('video').ended)
      });
      await page.click('#pre-video-continue');
      continue;
    }
    const shown = await page.evaluate(() => {
      const app = document.getElementById('app');
      const buttons = [...document.querySelectorAll('#response-buttons button')];
      return {
        session: app.dataset.session,
        trial: Number(app.dataset.trial),
        videoEnded: document.getElementById('video').ended,
        enabled: buttons.filter((b) => !b.disabled).length,
        practiceBadge: !document.getElementById('practice-badge').hidden,
        focused: document.activeElement.id,
        groupRole: document.getElementById('responses').getAttribute('role'),
      };
    });
    return Object.assign({passed, done: false}, shown);
  }
}

async function answerByClick(page, label) {
  await page.waitForTimeout(kThinkMs);
  await page.click(`#response-buttons button[data-response="${label}"]`);
}

// Collects the page's POST bodies, its stimulus requests and the /api/next answers it got.
function watchRequests(page, sink) {
  page.on('request', (request) => {
    const url = new URL(request.url());
    if (request.method() === 'POST' && url.pathname.startsWith('/api/')) {
      sink.posts.push({path: url.pathname, body: request.postData()});
    }
    if (url.pathname.startsWith('/stimuli/')) {
      sink.stimuli.push({path: url.pathname, type: request.resourceType()});
    }
  });
  page.on('response', async (response) => {
    if (new URL(response.url()).pathname === '/api/next' && response.ok()) {
      sink.nexts.push(await response.json());
    }
  });
}

async function main() {
  const started = Date.now();
  const temp = fs.mkdtempSync(path.join(os.tmpdir(), 'plavis-page-'));
  let server = null;
  let baseUrl = process.env.PLAVIS_SERVER_URL;
  let adminToken = process.env.PLAVIS_ADMIN_TOKEN;
  const usingMock = !baseUrl;
  const {design, durationS} = makeExperiment(temp);
  const stimulusMs = durationS * 1000;  // ffprobe's duration of the stimuli
  if (usingMock) {
    server = await startMockServer({experimentDir: temp});
    baseUrl = server.url;
    adminToken = server.adminToken;
  } else if (!adminToken) {
    throw new Error('PLAVIS_SERVER_URL is set: set PLAVIS_ADMIN_TOKEN too (printed by serve)');
  }
  log(`server: ${baseUrl} (${usingMock ? 'mock' : 'real'}), experiment ${temp}`);

  const api = async (method, route, token, body) => {
    const response = await fetch(baseUrl + route, {
      method,
      headers: Object.assign(
          {'Content-Type': 'application/json'}, token ? {Authorization: 'Bearer ' + token} : {}),
      body: body === undefined ? undefined : JSON.stringify(body),
    });
    const text = await response.text();
    return {status: response.status, text, json: /^[[{]/.test(text) ? JSON.parse(text) : null};
  };
  const labelOfKey = Object.fromEntries(design.responses.map((r) => [r.key, r.label]));

  const browser = await chromium.launch({
    executablePath: kChromium,
    headless: true,
    args: [
      '--no-sandbox', '--disable-gpu', '--disable-background-networking',
      '--autoplay-policy=no-user-gesture-required'
    ],
  });
  const expected = new Map();  // "session/trial" → {response, via}
  const seen = {posts: [], stimuli: [], nexts: []};
  const posts = seen.posts;
  try {
    // ------------------------------------------------------------------ first browser (fr)
    const probes = {};  // "session/trial" → the test's own rt (kRtProbe), collected per page
    const playbacks = {};  // "session/trial" → {playing, ended} of its video (kRtProbe)
    const context1 = await browser.newContext({viewport: {width: 1280, height: 900}});
    await context1.addInitScript(kRtProbe);
    const page = await context1.newPage();
    const pageErrors = [];
    page.on('pageerror', (error) => pageErrors.push(error.message));
    watchRequests(page, seen);
    let token = null;
    page.on('response', async (response) => {
      if (new URL(response.url()).pathname === '/api/participants') {
        const created = (await response.json()).token;
        if (created) token = created;
      }
    });
    // The creation's answer is lost once (docs/EXPERIMENT-PAGE.md, "Network failures and
    // idempotence"): the server creates the participant, the page sees a 503 and retries with the
    // same idempotency key, and gets that participant back instead of creating a second one.
    const creations = [];
    await page.route('**/api/participants', async (route) => {
      creations.push(JSON.parse(route.request().postData()));
      if (creations.length > 1) return route.continue();
      await route.fetch();  // reaches the server, which creates the participant
      await route.fulfill(
          {status: 503, contentType: 'application/json', body: '{"error":"test: answer lost"}'});
    });
    await page.goto(baseUrl + '/');
    await page.waitForSelector('#app[data-ready="true"]');
    assert.equal(await page.textContent('#start-button'), kStrings.fr.start);
    assert.equal(await page.getAttribute('html', 'lang'), 'fr');
    assert.equal(await page.evaluate(() => document.activeElement.id), 'start-button');
    await page.click('#start-button');

    // nil/0: the practice trial after the session's instructions; answered by a click.
    let shown = await advance(page);
    assert.equal(shown.passed.length, 1, 'one instruction screen before nil/0');
    assert.equal(shown.passed[0].title, kStrings.fr.instructions_title);
    assert.equal(shown.passed[0].text, kStrings.fr.instructions_nil);
    assert.equal(shown.passed[0].focused, 'message-continue');
    assert.deepEqual([shown.session, shown.trial], ['nil', 0]);
    assert.equal(shown.practiceBadge, true, 'trial 0 is practice');
    assert.equal(shown.videoEnded, true, 'buttons enabled only after playback ended');
    assert.equal(shown.enabled, 10);
    assert.equal(shown.groupRole, 'group');
    assert.equal(shown.focused, 'responses', 'focus moves to the response group');
    assert.match(token, /^[0-9a-f]{32}$/);
    assert.equal(creations.length, 2, 'the lost creation was retried');
    assert.match(creations[0].idempotency_key, /^[0-9a-f]{32}$/);
    assert.equal(creations[1].idempotency_key, creations[0].idempotency_key, 'the same key');
    const afterRetry = await api('GET', '/api/admin/status', adminToken);
    assert.equal(afterRetry.json.participants, 1, 'the retry created nobody');
    assert.equal(await page.evaluate(() => document.getElementById('app').dataset.participant),
                 'p0001');
    await page.unroute('**/api/participants');
    // Preloading: by the time nil/0 can be answered, the page has fetched its stimulus and the
    // next three the server listed, with fetch() (Blob URLs), never as <video> media requests.
    const first = seen.nexts.find((n) => n.session === 'nil' && n.trial === 0);
    assert.equal(first.preload.length, 3);
    const fetched = new Set(seen.stimuli.map((r) => r.path));
    for (const url of [first.stimulus_url, ...first.preload]) {
      assert.ok(fetched.has(url), `${url} preloaded before nil/0 is answered`);
    }
    expected.set('nil/0', {response: 'b', via: 'click'});
    await answerByClick(page, 'b');

    // During playback of nil/1 the buttons are disabled and a key press is ignored (the stored
    // answer of nil/1 must be the later double click's "g", not this "b").
    const during =
        await (await page.waitForFunction(() => {
          const app = document.getElementById('app');
          const video = document.getElementById('video');
          if (app.dataset.trial !== '1' || video.paused || video.ended || video.currentTime === 0) {
            return false;
          }
          const buttons = [...document.querySelectorAll('#response-buttons button')];
          return {
            disabled: buttons.filter((b) => b.disabled).length,
            ariaDisabled: document.getElementById('responses').getAttribute('aria-disabled'),
          };
        }, null, {timeout: kTrialTimeoutMs, polling: 10})).jsonValue();
    assert.deepEqual(during, {disabled: 10, ariaDisabled: 'true'});
    await page.keyboard.press('b');
    shown = await advance(page);
    assert.deepEqual([shown.session, shown.trial, shown.practiceBadge], ['nil', 1, false]);
    expected.set('nil/1', {response: 'g', via: 'dblclick'});
    await page.waitForTimeout(kThinkMs);
    await page.dblclick('#response-buttons button[data-response="g"]');  // stored once

    // Reload mid-session: the stored token is offered, the page resumes at nil/2, the first
    // unanswered trial (trial numbers run 0, 1, 2... within a session: contract).
    await page.waitForFunction(
        () => document.getElementById('app').dataset.screen === 'message', null,
        {timeout: kTrialTimeoutMs});  // the break: nil/1 is stored
    Object.assign(probes, await page.evaluate(() => window.__rtProbe));  // a reload clears it
    Object.assign(playbacks, await page.evaluate(() => window.__playback));
    await page.reload();
    await page.waitForSelector('#app[data-ready="true"]');
    assert.equal(await page.inputValue('#token-input'), token, 'token kept in localStorage');
    await page.click('#start-button');
    shown = await advance(page);
    // No instructions again in the middle of a session; the break due before trial 2
    // (break_every 2) is shown.
    assert.deepEqual(
        shown.passed.map((p) => [p.title, p.text]), [[kStrings.fr.break_title, kStrings.fr.break]]);
    assert.deepEqual([shown.session, shown.trial], ['nil', 2]);
    // By keyboard: key "j" is the label "Z" (design "responses").
    expected.set('nil/2', {response: labelOfKey.j, via: 'key'});
    await page.waitForTimeout(kThinkMs);
    await page.keyboard.press('j');

    // plf: instructions + warning, the cross-fade pre-video, then plf/0, whose first POST fails
    // with 503 once: the page retries the same body and the response is stored once.
    shown = await advance(page);
    assert.deepEqual(shown.passed.map((p) => p.kind), ['message', 'pre_video']);
    assert.equal(shown.passed[0].text, kStrings.fr.instructions_plf);
    assert.equal(shown.passed[0].warning, kStrings.fr.warning_plf);
    assert.equal(shown.passed[1].ended, true, 'continue offered after the pre-video ended');
    assert.deepEqual([shown.session, shown.trial, shown.practiceBadge], ['plf', 0, true]);
    const shotStart = Date.now();
    // The look: the video at its natural size (384 x 576), centred; the progress bar's ARIA
    // values after the 3 answers of nil.
    const layout = await page.evaluate(() => {
      const video = document.getElementById('video');
      const box = video.getBoundingClientRect();
      const bar = document.getElementById('progress');
      return {
        natural: [video.videoWidth, video.videoHeight],
        shown: [box.width, box.height],
        centreOffset: box.left + box.width / 2 - document.documentElement.clientWidth / 2,
        aria: [bar.getAttribute('aria-valuenow'), bar.getAttribute('aria-valuemax')],
      };
    });
    assert.deepEqual(layout.natural, [384, 576]);
    assert.deepEqual(layout.shown, [384, 576]);
    assert.ok(Math.abs(layout.centreOffset) <= 1, `video centre off by ${layout.centreOffset} px`);
    assert.deepEqual(layout.aria, ['3', '6']);
    fs.mkdirSync(path.dirname(kScreenshot), {recursive: true});
    await page.screenshot({path: kScreenshot});
    if (usingMock) {
      await api('POST', '/__mock/fail', null, {path: '/api/responses', status: 503, times: 1});
    } else {
      let failed = false;
      await page.route('**/api/responses', async (route) => {
        if (failed) return route.continue();
        failed = true;
        await route.fulfill({
          status: 503,
          contentType: 'application/json',
          body: '{"error":"test: injected failure"}'
        });
      });
    }
    // The screenshot and the failure set-up happen between enabling and the click: add them.
    expected.set('plf/0', {response: 'v', via: 'click after 503', extraMs: Date.now() - shotStart});
    await answerByClick(page, 'v');
    await page.waitForFunction(
        () => document.getElementById('app').dataset.trial !== '0', null,
        {timeout: kTrialTimeoutMs});
    await page.unrouteAll({behavior: 'wait'});
    assert.deepEqual(pageErrors, []);
    Object.assign(probes, await page.evaluate(() => window.__rtProbe));
    Object.assign(playbacks, await page.evaluate(() => window.__playback));
    await context1.close();

    // ------------------------------------------------------------------ another browser (en)
    // Resumes from the token typed in; the current stimulus is first served slowly (loading
    // state visible) and as bytes that are not a video (error event, play_failed, replay).
    const next = await api('GET', '/api/next', token);
    assert.equal(next.status, 200);
    assert.deepEqual([next.json.session, next.json.trial], ['plf', 1]);
    const brokenUrl = next.json.stimulus_url;
    const context2 = await browser.newContext({viewport: {width: 1280, height: 900}});
    await context2.addInitScript(kRtProbe);
    const page2 = await context2.newPage();
    page2.on('pageerror', (error) => pageErrors.push(error.message));
    watchRequests(page2, seen);
    let brokenServed = 0;
    await page2.route('**' + brokenUrl, async (route) => {
      if (brokenServed++ > 0) return route.continue();
      await new Promise((resolve) => setTimeout(resolve, 800));
      await route.fulfill({status: 200, contentType: 'video/mp4', body: 'this is not a video'});
    });
    await page2.goto(baseUrl + '/?lang=en');
    await page2.waitForSelector('#app[data-ready="true"]');
    assert.equal(await page2.textContent('#start-button'), kStrings.en.start);
    assert.equal(await page2.inputValue('#token-input'), '', 'a fresh browser has no token');
    await page2.fill('#token-input', 'f'.repeat(32));  // an unknown code: refused, said so
    await page2.click('#start-button');
    await page2.waitForFunction(
        (text) => document.getElementById('start-error').textContent === text,
        kStrings.en.resume_failed, {timeout: kTrialTimeoutMs});
    assert.equal(await page2.evaluate(() => document.activeElement.id), 'token-input');
    await page2.fill('#token-input', token);
    await page2.click('#start-button');
    await page2.waitForSelector('#loading', {state: 'visible', timeout: kTrialTimeoutMs});
    await page2.waitForSelector('#play-failed', {state: 'visible', timeout: kTrialTimeoutMs});
    assert.equal(await page2.textContent('#play-failed p'), kStrings.en.play_failed);
    await page2.click('#replay-button');
    // A lost acknowledgement: the server stores the response, the page sees 503 and re-sends.
    let lostAcks = 0;
    await page2.route('**/api/responses', async (route) => {
      if (lostAcks++ > 0) return route.continue();
      await route.fetch();
      await route.fulfill(
          {status: 503, contentType: 'application/json', body: '{"error":"test: answer lost"}'});
    });
    shown = await advance(page2);
    assert.deepEqual([shown.session, shown.trial], ['plf', 1]);
    assert.equal(brokenServed, 2, 'the stimulus was fetched again after the failure');
    expected.set('plf/1', {response: 'd', via: 'click, ack lost'});
    await answerByClick(page2, 'd');
    // plf/2 stalls: 50 ms into playback the test pauses the video and fires 'waiting', and
    // resumes it kStallMs later; the page must report a stall (waiting > 2 s) and still count
    // rt_first_frame_ms from the first frame.
    await page2.waitForFunction(
        () => document.getElementById('app').dataset.screen === 'message', null,
        {timeout: kTrialTimeoutMs});  // the break before plf/2
    await page2.evaluate((stallMs) => {
      const video = document.getElementById('video');
      video.addEventListener('playing', () => setTimeout(() => {
                                          video.pause();
                                          video.dispatchEvent(new Event('waiting'));
                                          setTimeout(() => video.play(), stallMs);
                                        }, 50), {once: true});
    }, kStallMs);
    shown = await advance(page2);
    await page2.unrouteAll({behavior: 'wait'});
    assert.deepEqual([shown.session, shown.trial], ['plf', 2]);
    assert.deepEqual(shown.passed.map((p) => p.title), [kStrings.en.break_title]);
    expected.set('plf/2', {response: 'n', via: 'click after a stall', stallMs: kStallMs});
    await answerByClick(page2, 'n');
    shown = await advance(page2);
    assert.equal(shown.done, true);
    assert.equal(await page2.textContent('#message-text'), kStrings.en.done);
    assert.equal(
        await page2.textContent('#progress-text'),
        kStrings.en.progress.replace('{done}', '6').replace('{total}', '6'));
    assert.deepEqual(pageErrors, []);
    Object.assign(probes, await page2.evaluate(() => window.__rtProbe));
    Object.assign(playbacks, await page2.evaluate(() => window.__playback));
    await context2.close();

    // ------------------------------------------------------------------ what the server holds
    const exported = await api('GET', '/api/admin/export', adminToken);
    assert.equal(exported.status, 200);
    const [header, ...lines] = exported.text.trim().split('\n');
    const columns = header.split('\t');
    const rows =
        lines.map((line) => Object.fromEntries(line.split('\t').map((v, i) => [columns[i], v])));
    assert.equal(rows.length, expected.size, 'exactly one stored response per trial');
    const keys = rows.map((r) => r.session + '/' + r.trial);
    assert.deepEqual([...new Set(keys)].sort(), [...expected.keys()].sort());
    for (const row of rows) {
      const key = row.session + '/' + row.trial;
      const want = expected.get(key);
      assert.equal(row.response, want.response, `${key} (${want.via})`);
      assert.equal(row.practice, row.trial === '0' ? '1' : '0', `${key}: practice flag`);
      const rt = Number(row.rt_ms);
      const rtFirst = Number(row.rt_first_frame_ms);
      // From the enabling of the buttons: at least the test's wait, and the time the test's own
      // probe saw between the enabling and the answering event.
      const waited = kThinkMs + (want.extraMs || 0);
      assert.ok(rt >= waited, `${key}: rt_ms ${rt}, waited ${waited}`);
      assert.ok(key in probes, `${key}: the probe saw no answer`);
      assert.ok(rt >= probes[key] - 1 && rt <= probes[key] + kRtProbeLagMs,
                `${key}: rt_ms ${rt}, the probe's ${probes[key].toFixed(1)} ms`);
      // From the first frame: the whole stimulus (0.5 s, buttons enabled at its end) + rt_ms;
      // at most the playback the probe saw (longer than the file on a loaded machine, and with
      // the stalled trial's pause) and the slack.
      const playback = rtFirst - rt - (want.stallMs || 0);
      const seen = playbacks[key];
      assert.ok(seen && seen.playing !== undefined && seen.ended !== undefined,
                `${key}: the probe saw no playback`);
      const seenMs = seen.ended - seen.playing;
      assert.ok(
          playback >= stimulusMs - 60 &&
              rtFirst - rt <= Math.max(stimulusMs + (want.stallMs || 0), seenMs) + kPlaybackSlackMs,
          `${key}: rt_first_frame_ms - rt_ms = ${rtFirst - rt} ms for a ${stimulusMs} ms video ` +
              `(stall ${want.stallMs || 0} ms), played in ${seenMs.toFixed(0)} ms as the probe saw`);
      const span = Date.parse(row.answered_at) - Date.parse(row.presented_at);
      assert.ok(Math.abs(span - rtFirst) <= 2, `${key}: answered_at - presented_at = ${span}`);
      log(`  ${key} ${row.response} (${want.via}) rt_ms ${rt} rt_first_frame_ms ${rtFirst}`);
    }

    // The page's side: one POST per trial except the two failures, each re-sent byte for byte.
    const responsePosts = posts.filter((p) => p.path === '/api/responses');
    const byTrial = new Map();
    for (const p of responsePosts) {
      const body = JSON.parse(p.body);
      const key = body.session + '/' + body.trial;
      byTrial.set(key, (byTrial.get(key) || []).concat([p.body]));
    }
    for (const key of expected.keys()) {
      const sent = byTrial.get(key) || [];
      const want = key === 'plf/0' || key === 'plf/1' ? 2 : 1;
      assert.equal(sent.length, want, `${key}: ${sent.length} POSTs`);
      assert.ok(sent.every((b) => b === sent[0]), `${key}: the retry sends the same body`);
    }
    assert.deepEqual(
        seen.stimuli.filter((r) => r.type !== 'fetch'), [],
        'stimuli are fetched whole (Blob URLs), never streamed by <video>');
    const events = posts.filter((p) => p.path === '/api/events').map((p) => JSON.parse(p.body));
    const errorEvents = events.filter((e) => e.kind === 'error' && e.detail.includes('MediaError'));
    assert.equal(errorEvents.length, 1, 'the broken stimulus was reported once');
    assert.ok(errorEvents[0].detail.startsWith(next.json.stimulus), errorEvents[0].detail);
    const plf2 = seen.nexts.find((n) => n.session === 'plf' && n.trial === 2);
    const stalls = events.filter((e) => e.kind === 'stall');
    assert.equal(stalls.length, 1, 'one stall reported');
    assert.ok(stalls[0].detail.startsWith(plf2.stimulus + ': waiting > 2000 ms'), stalls[0].detail);

    const status = await api('GET', '/api/admin/status', adminToken);
    assert.equal(status.json.participants, 1);
    assert.equal(status.json.responses, 6);
    if (usingMock) {
      const counters = (await api('GET', '/__mock/counters')).json;
      // 6 first POSTs reached the store (the 503 one never did), + the re-sent lost ack.
      assert.deepEqual(counters, {response_posts: 7, stored: 6, duplicates: 1});
      const stored = (await api('GET', '/__mock/events')).json;
      assert.equal(stored.filter((e) => e.kind === 'error').length, errorEvents.length);
      assert.equal(stored.filter((e) => e.kind === 'stall').length, 1);
    }
    for (const e of events) log(`  event ${e.kind}: ${e.detail}`);
    log(`ok: ${expected.size} trials, ${responsePosts.length} response POSTs, ` +
        `${events.length} events, screenshot ${path.relative(kRoot, kScreenshot)}, ` +
        `${((Date.now() - started) / 1000).toFixed(1)} s`);
  } finally {
    await browser.close();
    if (server) await server.close();
    fs.rmSync(temp, {recursive: true, force: true});
  }
}

main().catch((error) => {
  process.stderr.write('FAIL: ' + (error.stack || error) + '\n');
  process.exit(1);
});
