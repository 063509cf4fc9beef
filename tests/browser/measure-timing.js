// Measures, in Debian's headless chromium, how the page's two response-time origins relate for
// one stimulus: first requestVideoFrameCallback frame → 'ended' (when the page enables the
// buttons), against the file's duration. Figures quoted in docs/EXPERIMENT-PAGE.md.
//
//   node tests/browser/measure-timing.js [RUNS]
'use strict';

const fs = require('fs');
const os = require('os');
const path = require('path');
const {chromium} = require('playwright-core');
const {makeExperiment} = require('./make-experiment');
const {startMockServer} = require('./mock-server');

async function main() {
  const runs = Number(process.argv[2] || 10);
  const temp = fs.mkdtempSync(path.join(os.tmpdir(), 'plavis-timing-'));
  const {durationS} = makeExperiment(temp);
  const server = await startMockServer({experimentDir: temp});
  const browser = await chromium.launch({
    executablePath: process.env.PLAVIS_CHROMIUM || '/usr/bin/chromium',
    args: [
      '--no-sandbox', '--disable-gpu', '--disable-background-networking',
      '--autoplay-policy=no-user-gesture-required'
    ],
  });
  try {
    const page = await browser.newPage();
    await page.goto(server.url + '/');
    const rows = [];
    for (let i = 0; i < runs; ++i) {
      rows.push(await page.evaluate(async () => {
        const blob = await (await fetch('/stimuli/plf/plf_aba.mp4')).blob();
        const video = document.createElement('video');
        document.body.append(video);
        const frames = [];
        const onFrame = (now, meta) => {
          frames.push(meta);
          video.requestVideoFrameCallback(onFrame);
        };
        video.requestVideoFrameCallback(onFrame);
        let endedAt = 0;
        const ended = new Promise((resolve) => video.addEventListener('ended', () => {
          endedAt = performance.now();
          resolve();
        }));
        video.src = URL.createObjectURL(blob);
        await video.play();
        await ended;
        video.remove();
        return {
          frames: frames.length,
          lastMediaTime: frames[frames.length - 1].mediaTime,
          firstToLastFrameMs:
              frames[frames.length - 1].expectedDisplayTime - frames[0].expectedDisplayTime,
          firstToEndedMs: endedAt - frames[0].expectedDisplayTime,
        };
      }));
    }
    const median = (values) => values.slice().sort((a, b) => a - b)[Math.floor(values.length / 2)];
    const f = (key) => median(rows.map((r) => r[key])).toFixed(1);
    process.stdout.write(
        `file duration (ffprobe) ${(durationS * 1000).toFixed(0)} ms, ${rows[0].frames} frames ` +
        `presented (last at media time ${rows[0].lastMediaTime} s); medians over ${runs} runs: ` +
        `first → last frame ${f('firstToLastFrameMs')} ms, first frame → 'ended' ` +
        `${f('firstToEndedMs')} ms\n`);
  } finally {
    await browser.close();
    await server.close();
    fs.rmSync(temp, {recursive: true, force: true});
  }
}

main().catch((error) => {
  process.stderr.write((error.stack || String(error)) + '\n');
  process.exit(1);
});
