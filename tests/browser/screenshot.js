// A screenshot of the participant page at the first answerable trial of a session, clicking "b"
// through the trials before it (used for docs/img/experiment-page-natural.png):
//   plavis serve demo-out/experiment --port 8765 &
//   node tests/browser/screenshot.js http://127.0.0.1:8765/ out.png natural
'use strict';
const {chromium} = require('playwright-core');

(async () => {
  const [url, out, session] = process.argv.slice(2);
  if (!url || !out || !session) {
    process.stderr.write('usage: node screenshot.js URL OUT.png SESSION\n');
    process.exit(2);
  }
  const browser = await chromium.launch({
    executablePath: process.env.PLAVIS_CHROMIUM || '/usr/bin/chromium',
    args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking',
           '--autoplay-policy=no-user-gesture-required'],
  });
  const page = await browser.newPage({viewport: {width: 1280, height: 900}});
  await page.goto(url + '?new=1');
  await page.waitForSelector('#app[data-ready="true"]');
  await page.click('#start-button');
  for (let i = 0; i < 2000; i++) {
    const [screen, answerable, current] = await page.evaluate(() => {
      const app = document.getElementById('app');
      return [app.dataset.screen, app.dataset.answerable, app.dataset.session];
    });
    if (screen === 'done') break;
    if (screen === 'message' && !(await page.isHidden('#message-continue'))) {
      await page.click('#message-continue');
    } else if (!(await page.isHidden('#pre-video-continue'))) {
      await page.click('#pre-video-continue');
    } else if (screen === 'trial' && answerable === 'true') {
      if (current === session) {
        await page.screenshot({path: out});
        process.stderr.write(`wrote ${out}\n`);
        break;
      }
      await page.click('#response-buttons button[data-response="b"]');
    }
    await page.waitForTimeout(100);
  }
  await browser.close();
})();
