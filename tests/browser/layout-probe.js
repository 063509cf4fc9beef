// Measures, in Debian's headless chromium, what the trial screen looks like in given windows:
// the arrangement (stacked or side by side), the video's size, a response button's size, and
// whether anything scrolls, at the first answerable trial of a new participant (the mock server,
// the browser test's experiment). Figures quoted in docs/EXPERIMENT-PAGE.md "What fits where".
//
//   node tests/browser/layout-probe.js [WIDTHxHEIGHT ...]
'use strict';

const fs = require('fs');
const os = require('os');
const path = require('path');
const {chromium} = require('playwright-core');
const {makeExperiment} = require('./make-experiment');
const {startMockServer} = require('./mock-server');

const kDefaultWindows = [
  '1920x1080', '1280x900', '1366x768', '1366x657', '1280x720', '1024x768', '768x1024', '390x844',
  '844x390', '360x640', '640x360'
];

async function probe(browser, url, width, height) {
  const context = await browser.newContext({viewport: {width, height}, deviceScaleFactor: 1});
  try {
    const page = await context.newPage();
    await page.goto(url + '/?new=1');
    await page.waitForSelector('#app[data-ready="true"]');
    await page.click('#start-button');
    await page.click('#message-continue');  // the first session's instructions
    await page.waitForSelector('#app[data-answerable="true"]', {timeout: 15000});
    return await page.evaluate(() => {
      const video = document.getElementById('video').getBoundingClientRect();
      const button = document.querySelector('#response-buttons button').getBoundingClientRect();
      const main = document.querySelector('main');
      const areas = getComputedStyle(document.getElementById('screen-trial')).gridTemplateAreas;
      const scrolls = document.documentElement.scrollHeight > window.innerHeight ||
          main.scrollHeight > main.clientHeight;
      return {
        layout: areas.includes('stage caption') ? 'side by side' : 'stacked',
        video: `${video.width.toFixed(0)} x ${video.height.toFixed(0)}`,
        button: `${button.width.toFixed(0)} x ${button.height.toFixed(0)}`,
        scrolls,
      };
    });
  } finally {
    await context.close();
  }
}

async function main() {
  const windows = process.argv.length > 2 ? process.argv.slice(2) : kDefaultWindows;
  const temp = fs.mkdtempSync(path.join(os.tmpdir(), 'plavis-layout-'));
  makeExperiment(temp);
  const server = await startMockServer({experimentDir: temp});
  const browser = await chromium.launch({
    executablePath: process.env.PLAVIS_CHROMIUM || '/usr/bin/chromium',
    args: [
      '--no-sandbox', '--disable-gpu', '--disable-background-networking',
      '--autoplay-policy=no-user-gesture-required'
    ],
  });
  try {
    console.log('| window | layout | video | a button | scrolls |');
    console.log('| --- | --- | --- | --- | --- |');
    for (const w of windows) {
      const [width, height] = w.split('x').map(Number);
      if (!(width > 0 && height > 0)) throw new Error(`${w}: expected WIDTHxHEIGHT, e.g. 1366x768`);
      const r = await probe(browser, server.url, width, height);
      console.log(
          `| ${width} × ${height} | ${r.layout} | ${r.video} | ${r.button} | ` +
          `${r.scrolls ? 'yes' : 'no'} |`);
    }
  } finally {
    await browser.close();
    await server.close();
    fs.rmSync(temp, {recursive: true, force: true});
  }
}

main().catch((error) => {
  process.stderr.write('layout-probe: ' + (error.stack || error) + '\n');
  process.exit(1);
});
