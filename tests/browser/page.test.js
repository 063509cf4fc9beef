// The participant page for real participants (docs/EXPERIMENT-PAGE.md, "What fits where"): at the
// commonest laptop windows and on a phone held both ways, with touch, every trial fits the window
// without scrolling; the buttons show the design's texts (« j », « r ») while the log keeps the
// codes (Z, R); the whole session can be done with the keyboard alone; and an axe-core audit of
// every screen (WCAG 2.0 and 2.1, levels A and AA) finds no violation. Writes one screenshot per
// window.
//
//   cd tests/browser && npm install && node page.test.js       (against the mock server)
//   PLAVIS_SERVER_URL=... PLAVIS_ADMIN_TOKEN=... node page.test.js   (against plavis serve, on a
//   fresh folder made by make-experiment.js)
'use strict';

const assert = require('assert/strict');
const fs = require('fs');
const os = require('os');
const path = require('path');
const axe = require('axe-core');
const {chromium} = require('playwright-core');
const {makeExperiment} = require('./make-experiment');
const {startMockServer} = require('./mock-server');

const kRoot = path.resolve(__dirname, '..', '..');
const kStrings =
    JSON.parse(fs.readFileSync(path.join(kRoot, 'experiment/web/strings/fr.json'), 'utf8'));
const kChromium = process.env.PLAVIS_CHROMIUM || '/usr/bin/chromium';
// docs/img/ when run by hand; scripts/browser-test.sh points it at the build folder.
const kShotDir = process.env.PLAVIS_SCREENSHOT_DIR || path.join(kRoot, 'docs', 'img');
const kTimeoutMs = 15000;
const kAxeTags = ['wcag2a', 'wcag2aa', 'wcag21a', 'wcag21aa'];

// The natural size of the stimuli (thesis 5.4.1.2: a window of 384 x 576 pixels).
const kNatural = {
  width: 384,
  height: 576
};
// A touch target of at least 44 x 44 CSS px (WCAG 2.5.5; Apple's and Google's guidelines).
const kMinTarget = 44;
// The video never smaller than half its natural height (288 px), whatever the window.
const kMinVideoHeight = kNatural.height / 2;

// The windows (CSS px) and how each is driven. `natural`: the video must be at its natural
// size there (the two laptop windows have the room, side by side: 576 px of video + header
// and footer < 720 px). `layout`: which arrangement the window gets (style.css: side by side
// for landscape windows under 880 px high).
const kWindows = [
  {name: '1366x768', width: 1366, height: 768, input: 'keyboard', layout: 'side', natural: true},
  {name: '1280x720', width: 1280, height: 720, input: 'mouse', layout: 'side', natural: true},
  {name: '390x844', width: 390, height: 844, input: 'touch', layout: 'stacked', natural: false},
  {name: '844x390', width: 844, height: 390, input: 'touch', layout: 'side', natural: false},
];

// What each window answers, trial by trial (session/trial → the code to answer); the codes Z
// and R are reached through the buttons that show « j » and « r ».
const kAnswers = {
  'nil/0': 'Z',
  'nil/1': 'R',
  'nil/2': 'b',
  'plf/0': 'd',
  'plf/1': 'Z',
  'plf/2': 'n',
};

function log(message) {
  process.stderr.write(message + '\n');
}

// Runs axe-core on the page as it is now; returns the violations (none expected) and the ids of
// the rules axe could not decide ("incomplete", reported, not failed).
async function audit(page) {
  if (!(await page.evaluate(() => typeof window.axe === 'object'))) {
    await page.evaluate(axe.source);
  }
  return page.evaluate(async (tags) => {
    const result = await window.axe.run(document, {runOnly: {type: 'tag', values: tags}});
    return {
      violations: result.violations.map(
          (v) => ({
            id: v.id,
            help: v.help,
            nodes: v.nodes.map((n) => n.target.join(' ') + ': ' + n.failureSummary),
          })),
      incomplete: result.incomplete.map((v) => v.id),
    };
  }, kAxeTags);
}

// The boxes the layout checks need, in CSS px of the viewport.
function measure(page) {
  return page.evaluate(() => {
    const box = (node) => {
      const r = node.getBoundingClientRect();
      return {
        left: r.left,
        top: r.top,
        right: r.right,
        bottom: r.bottom,
        width: r.width,
        height: r.height
      };
    };
    const main = document.querySelector('main');
    const doc = document.documentElement;
    return {
      viewport: {width: window.innerWidth, height: window.innerHeight},
      page: {width: doc.scrollWidth, height: doc.scrollHeight},
      mainScroll: {height: main.scrollHeight, client: main.clientHeight},
      video: box(document.getElementById('video')),
      trial: box(document.getElementById('screen-trial')),
      caption: box(document.querySelector('#screen-trial .caption')),
      group: box(document.getElementById('responses')),
      choose: box(document.getElementById('choose-label')),
      progress: box(document.getElementById('progress')),
      buttons: [...document.querySelectorAll('#response-buttons button')].map(
          (b) => ({
            code: b.dataset.response,
            text: b.querySelector('.label').textContent,
            box: box(b),
          })),
    };
  });
}

const inside = (b, v) =>
    b.left >= -0.5 && b.top >= -0.5 && b.right <= v.width + 0.5 && b.bottom <= v.height + 0.5;
const overlap = (a, b) => a.left < b.right - 0.5 && b.left < a.right - 0.5 &&
    a.top < b.bottom - 0.5 && b.top < a.bottom - 0.5;

// The layout of an answerable trial in window `w`: nothing scrolls, everything a participant
// needs is inside the window, the video keeps its 2:3 shape and takes the room there is.
function checkTrialLayout(w, m, where) {
  const v = m.viewport;
  const at = `${w.name} ${where}`;
  assert.deepEqual(v, {width: w.width, height: w.height}, `${at}: viewport`);
  assert.ok(
      m.page.height <= v.height && m.page.width <= v.width,
      `${at}: the page scrolls (${m.page.width} x ${m.page.height} in ${v.width} x ${v.height})`);
  assert.ok(
      m.mainScroll.height <= m.mainScroll.client + 1,
      `${at}: main scrolls (${m.mainScroll.height} > ${m.mainScroll.client})`);
  for (const [name, b] of [['video', m.video], ['question', m.choose], ['progress', m.progress]]) {
    assert.ok(inside(b, v), `${at}: ${name} outside the window: ${JSON.stringify(b)}`);
  }
  assert.equal(m.buttons.length, 10);
  for (const {code, box} of m.buttons) {
    assert.ok(inside(box, v), `${at}: button ${code} outside the window: ${JSON.stringify(box)}`);
    assert.ok(
        box.width >= kMinTarget && box.height >= kMinTarget,
        `${at}: button ${code} is ${box.width} x ${box.height} (< ${kMinTarget})`);
    assert.ok(!overlap(box, m.video), `${at}: button ${code} over the video`);
  }
  // 2:3 within a pixel of rounding; never above the natural size.
  assert.ok(
      Math.abs(m.video.width * 3 - m.video.height * 2) <= 3,
      `${at}: video ${m.video.width} x ${m.video.height} is not 2:3`);
  assert.ok(m.video.width <= kNatural.width + 0.5, `${at}: video scaled up`);
  assert.ok(m.video.height >= kMinVideoHeight, `${at}: video only ${m.video.height} px high`);
  if (w.natural) {
    assert.deepEqual(
        [m.video.width, m.video.height], [kNatural.width, kNatural.height],
        `${at}: video not at its natural size`);
  }
  if (w.layout === 'side') {
    // Video on the left, the buttons to its right; the video as high as the trial allows.
    for (const {code, box} of m.buttons) {
      assert.ok(box.left >= m.video.right, `${at}: button ${code} not right of the video`);
    }
    if (!w.natural) {
      assert.ok(
          Math.abs(m.video.height - m.trial.height) <= 1,
          `${at}: video ${m.video.height} px high in a trial ${m.trial.height} px high`);
    }
  } else {
    // Caption, video, buttons one under the other; the video takes what the others leave,
    // or the whole width.
    for (const {code, box} of m.buttons) {
      assert.ok(box.top >= m.video.bottom, `${at}: button ${code} not under the video`);
    }
    const leftHeight = m.trial.height - m.caption.height - (m.group.bottom - m.video.bottom);
    assert.ok(
        Math.abs(m.video.height - leftHeight) <= 1 ||
            Math.abs(m.video.width - m.trial.width) <= 1 ||
            Math.abs(m.video.height - kNatural.height) <= 0.5,
        `${at}: video ${m.video.width} x ${m.video.height}, room ${m.trial.width} x ${leftHeight}`);
  }
}

// Presses a control the way window `w` is driven: Enter on the focused control for the
// keyboard (after checking it has the focus), a tap on a touch screen, else a mouse click.
async function press(page, w, selector) {
  if (w.input === 'keyboard') {
    const focused =
        await page.evaluate((s) => document.activeElement === document.querySelector(s), selector);
    assert.ok(focused, `${w.name}: ${selector} should have the focus`);
    await page.keyboard.press('Enter');
  } else if (w.input === 'touch') {
    await page.tap(selector);
  } else {
    await page.click(selector);
  }
}

// Answers `code`: by its key (keyboard window: on the first trial by Tab to the button and
// Enter instead, so that the buttons are reached by Tab too), by tap or by click.
async function answer(page, w, code, design, trialIndex) {
  const selector = `#response-buttons button[data-response="${code}"]`;
  if (w.input !== 'keyboard')
    return w.input === 'touch' ? page.tap(selector) : page.click(selector);
  if (trialIndex > 0) {
    return page.keyboard.press(design.responses.find((r) => r.label === code).key);
  }
  const order = design.responses.map((r) => r.label);
  for (let k = 0; k <= order.indexOf(code); ++k) await page.keyboard.press('Tab');
  assert.equal(
      await page.evaluate(() => document.activeElement.dataset.response), code,
      'Tab from the group reaches the buttons in order');
  return page.keyboard.press('Enter');
}

// What the page shows now: 'done', 'trial' (answerable), 'message' or 'pre_video' (continue
// offered), after waiting for one of them.
async function nextScreen(page) {
  const handle = await page.waitForFunction(() => {
    const app = document.getElementById('app');
    if (app.dataset.screen === 'done') return 'done';
    if (app.dataset.screen === 'trial' && app.dataset.answerable === 'true') return 'trial';
    if (app.dataset.screen === 'message' && !document.getElementById('message-continue').hidden)
      return 'message';
    if (!document.getElementById('pre-video-continue').hidden) return 'pre_video';
    return false;
  }, null, {timeout: kTimeoutMs, polling: 20});
  return handle.jsonValue();
}

function expectNoViolations(found, where) {
  assert.deepEqual(
      found.violations, [],
      `${where}: axe violations:\n` + JSON.stringify(found.violations, null, 2));
}

// One participant through the whole design in window `w`. Returns the participant id and
// the rules axe left undecided, per screen.
async function runWindow(browser, baseUrl, design, w) {
  const touch = w.input === 'touch';
  const context = await browser.newContext({
    viewport: {width: w.width, height: w.height},
    deviceScaleFactor: 1,
    hasTouch: touch,
    isMobile: touch,
  });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (error) => errors.push(error.message));
  // Every text the status line shows, in order (some last only a few milliseconds).
  await page.addInitScript(() => {
    window.statusLog = [];
    document.addEventListener('DOMContentLoaded', () => {
      const status = document.getElementById('status');
      new MutationObserver(() => window.statusLog.push(status.textContent))
          .observe(status, {childList: true, characterData: true, subtree: true});
    });
  });
  const events = [];  // the bodies of the page's POST /api/events
  page.on('request', (request) => {
    if (request.method() === 'POST' && new URL(request.url()).pathname === '/api/events') {
      events.push(JSON.parse(request.postData()));
    }
  });
  const undecided = new Map();  // screen → rule ids
  const auditHere = async (where) => {
    const found = await audit(page);
    expectNoViolations(found, `${w.name} ${where}`);
    if (found.incomplete.length) undecided.set(where, found.incomplete);
  };
  try {
    await page.goto(baseUrl + '/?new=1');
    await page.waitForSelector('#app[data-ready="true"]');
    // The buttons read the design's texts, in the design's order; the codes stay the labels.
    const buttons = await page.$$eval(
        '#response-buttons button',
        (all) => all.map((b) => [b.dataset.response, b.querySelector('.label').textContent]));
    assert.deepEqual(buttons, design.responses.map((r) => [r.label, r.text]));
    await auditHere('start');
    await press(page, w, '#start-button');

    const videoBoxes = [];
    let trialIndex = 0;
    for (;;) {
      const screen = await nextScreen(page);
      if (screen === 'done') break;
      if (screen === 'message') {
        const title = await page.textContent('#message-title');
        await auditHere('message ' + title);
        await press(page, w, '#message-continue');
        await page.waitForFunction(
            () => document.getElementById('app').dataset.screen !== 'message' ||
                document.getElementById('message-continue').hidden,
            null, {timeout: kTimeoutMs});
        continue;
      }
      if (screen === 'pre_video') {
        await auditHere('pre-video');
        await press(page, w, '#pre-video-continue');
        continue;
      }
      const key = await page.evaluate(() => {
        const app = document.getElementById('app');
        return app.dataset.session + '/' + app.dataset.trial;
      });
      const m = await measure(page);
      checkTrialLayout(w, m, key);
      videoBoxes.push([key, m.video]);
      if (key === 'plf/0') {  // a practice trial of point-light stimuli, buttons enabled
        if (w.input === 'mouse') await page.mouse.move(0, 0);  // no button drawn hovered
        await page.screenshot({path: path.join(kShotDir, `experiment-page-${w.name}.png`)});
        await auditHere('trial (answerable)');
      }
      const code = kAnswers[key];
      assert.ok(code, `${w.name}: unexpected trial ${key}`);
      await answer(page, w, code, design, trialIndex++);
      if (key === 'nil/0') {
        // The next trial while its video plays: buttons disabled, the layout as answerable.
        await page.waitForFunction(() => {
          const video = document.getElementById('video');
          return document.getElementById('app').dataset.trial === '1' && !video.paused &&
              video.currentTime > 0;
        }, null, {timeout: kTimeoutMs, polling: 10});
        await auditHere('trial (playing)');
      }
    }
    // The video never moved nor changed size between trials (practice or not, both sessions).
    for (const [key, box] of videoBoxes) {
      assert.deepEqual(box, videoBoxes[0][1], `${w.name}: the video moved at ${key}`);
    }
    assert.equal(videoBoxes.length, Object.keys(kAnswers).length);
    // The status line named what the participant read on the button, not the code.
    const prefix = kStrings.answered.split('{response}')[0];
    const said = (await page.evaluate(() => window.statusLog)).filter((t) => t.startsWith(prefix));
    assert.deepEqual(
        said,
        Object.values(kAnswers).map(
            (code) => kStrings.answered.replace(
                '{response}', design.responses.find((r) => r.label === code).text)));
    await auditHere('done');
    assert.deepEqual(errors, []);
    // One "layout" event (the window did not change), with the size measured here.
    const video = videoBoxes[0][1];
    assert.deepEqual(
        events.filter((e) => e.kind === 'layout').map((e) => e.detail),
        [`video ${Math.round(video.width)}x${Math.round(video.height)} in window ` +
         `${w.width}x${w.height} at 1 dppx`]);
    const participant =
        await page.evaluate(() => document.getElementById('app').dataset.participant);
    return {participant, undecided, video: videoBoxes[0][1]};
  } finally {
    await context.close();
  }
}

// A design written before buttons had texts: its buttons show the codes (served design without
// "text", as an old server would send it), and an unknown code on the start screen is refused
// with an audit of the error state.
async function checkOldDesignAndErrors(browser, baseUrl) {
  const context = await browser.newContext({viewport: {width: 1366, height: 768}});
  const page = await context.newPage();
  try {
    await page.route('**/api/design', async (route) => {
      const response = await route.fetch();
      const json = await response.json();
      for (const r of json.responses) delete r.text;
      await route.fulfill({response, json});
    });
    await page.goto(baseUrl + '/?new=1');
    await page.waitForSelector('#app[data-ready="true"]');
    const shown = await page.$$eval(
        '#response-buttons button .label', (all) => all.map((b) => b.textContent));
    assert.deepEqual(shown, ['b', 'd', 'g', 'v', 'z', 'Z', 'R', 'l', 'm', 'n']);
    await page.fill('#token-input', 'f'.repeat(32));
    await page.click('#start-button');
    await page.waitForFunction(
        (text) => document.getElementById('start-error').textContent === text,
        kStrings.resume_failed, {timeout: kTimeoutMs});
    expectNoViolations(await audit(page), 'start screen with an unknown code');
  } finally {
    await context.close();
  }
}

async function main() {
  const started = Date.now();
  const temp = fs.mkdtempSync(path.join(os.tmpdir(), 'plavis-layout-'));
  let server = null;
  let baseUrl = process.env.PLAVIS_SERVER_URL;
  let adminToken = process.env.PLAVIS_ADMIN_TOKEN;
  const {design} = makeExperiment(temp);
  if (!baseUrl) {
    server = await startMockServer({experimentDir: temp});
    baseUrl = server.url;
    adminToken = server.adminToken;
  } else if (!adminToken) {
    throw new Error('PLAVIS_SERVER_URL is set: set PLAVIS_ADMIN_TOKEN too (printed by serve)');
  }
  fs.mkdirSync(kShotDir, {recursive: true});
  const browser = await chromium.launch({
    executablePath: kChromium,
    headless: true,
    args: [
      '--no-sandbox', '--disable-gpu', '--disable-background-networking',
      '--autoplay-policy=no-user-gesture-required'
    ],
  });
  try {
    const participants = {};
    for (const w of kWindows) {
      const result = await runWindow(browser, baseUrl, design, w);
      participants[result.participant] = w.name;
      const undecided = [...result.undecided].map(([where, ids]) => `${where}: ${ids.join(' ')}`);
      log(`  ${w.name} (${w.input}, ${w.layout}): video ${result.video.width} x ` +
          `${result.video.height} at (${result.video.left}, ${result.video.top}); axe: 0 ` +
          `violations; undecided: ${undecided.join('; ') || 'none'}`);
    }
    await checkOldDesignAndErrors(browser, baseUrl);

    // The log keeps the codes: each participant's rows hold the answers given, Z and R
    // included, whatever the buttons showed.
    const response = await fetch(
        baseUrl + '/api/admin/export', {headers: {Authorization: 'Bearer ' + adminToken}});
    assert.equal(response.status, 200);
    const [header, ...lines] = (await response.text()).trim().split('\n');
    const columns = header.split('\t');
    const rows =
        lines.map((line) => Object.fromEntries(line.split('\t').map((v, i) => [columns[i], v])));
    for (const [participant, name] of Object.entries(participants)) {
      const mine = rows.filter((r) => r.participant === participant);
      const got = Object.fromEntries(mine.map((r) => [r.session + '/' + r.trial, r.response]));
      assert.deepEqual(got, kAnswers, `${name}: the stored responses`);
    }
    log(`ok: ${kWindows.length} windows, ${rows.length} answers stored as codes, screenshots in ` +
        `${path.relative(kRoot, kShotDir) || kShotDir}, ${
            ((Date.now() - started) / 1000).toFixed(1)} s`);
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
