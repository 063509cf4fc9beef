// Writes the browser test's experiment folder: experiment.json (2 sessions, 6 trials) and a tiny
// stimulus set (manifest.json + 0.5 s 384 x 576 H.264/AAC MP4s made with `ffmpeg -f lavfi`).
//
//   node tests/browser/make-experiment.js DIR     (then `plavis serve DIR`, or mock-server.js DIR)
'use strict';

const {execFileSync} = require('child_process');
const fs = require('fs');
const path = require('path');

const kDurationS = 0.5;
const kSize = '384x576';

// The 10 voiced consonants of experiment I (thesis 5.4.1.1): the SAMPA code the log keeps, the
// key (contract) and the French letter the button shows (docs/EXPERIMENT.md, "experiment.json":
// « j » for /Z/, « r » for /R/).
const kResponses = [
  ['b', 'b', 'b'],
  ['d', 'd', 'd'],
  ['g', 'g', 'g'],
  ['v', 'v', 'v'],
  ['z', 'z', 'z'],
  ['Z', 'j', 'j'],
  ['R', 'r', 'r'],
  ['l', 'l', 'l'],
  ['m', 'm', 'm'],
  ['n', 'n', 'n'],
].map(([label, key, text]) => ({label, key, text}));

// A point-light-like still: white 6 x 6 squares on black (the plf condition is white on black).
const kPlfDots = [
  [150, 250],
  [234, 250],
  [192, 300],
  [192, 330],
  [160, 380],
  [224, 380],
  [176, 372],
  [208, 372],
  [176, 392],
  [208, 392],
  [192, 368],
  [192, 398],
  [192, 440],
  [130, 330],
  [254, 330],
];

function ffmpeg(args) {
  execFileSync(
      'ffmpeg', ['-hide_banner', '-loglevel', 'error', '-y', ...args],
      {stdio: ['ignore', 'ignore', 'inherit']});
}

function makeVideo(file, {color, frequency, dots}) {
  fs.mkdirSync(path.dirname(file), {recursive: true});
  const boxes = (dots || []).map(([x, y]) => `drawbox=x=${x}:y=${y}:w=6:h=6:color=white:t=fill`);
  ffmpeg([
    '-f',
    'lavfi',
    '-i',
    `color=c=${color}:s=${kSize}:r=25:d=${kDurationS}`,
    '-f',
    'lavfi',
    '-i',
    `sine=frequency=${frequency}:sample_rate=48000:duration=${kDurationS}`,
    ...(boxes.length ? ['-vf', boxes.join(',')] : []),
    '-c:v',
    'libx264',
    '-pix_fmt',
    'yuv420p',
    '-preset',
    'ultrafast',
    '-c:a',
    'aac',
    '-b:a',
    '64k',
    '-shortest',
    '-movflags',
    '+faststart',
    file,
  ]);
}

// The file's duration as ffprobe reads it (the longest stream), in seconds: the test's
// independent measure of how long playback lasts.
function probeDurationS(file) {
  const out = execFileSync(
      'ffprobe', ['-v', 'error', '-show_entries', 'stream=duration', '-of', 'csv=p=0', file],
      {encoding: 'utf8'});
  return Math.max(...out.trim().split('\n').map(Number));
}

function makeExperiment(dir) {
  const setDir = path.join(dir, 'stimuli');
  const rows = [];
  for (const condition of ['nil', 'plf']) {
    for (const [token, consonant, frequency] of [['aba', 'b', 440], ['ada', 'd', 660]]) {
      const file = `${condition}/${condition}_${token}.mp4`;
      makeVideo(path.join(setDir, file), {
        color: 'black',
        frequency,
        dots: condition === 'plf' ? kPlfDots : null,
      });
      rows.push({
        file,
        id: `${condition}_${token}`,
        condition,
        container: 'mp4',
        audio_token: token,
        video_token: token,
        vowel: 'a',
        audio_consonant: consonant,
        video_consonant: consonant,
        mcgurk: false,
        snr_db: 0.0,
        video_duration_s: probeDurationS(path.join(setDir, file)),
      });
    }
  }
  makeVideo(
      path.join(setDir, 'crossfade-natural-plf.mp4'),
      {color: '0x303a48', frequency: 330, dots: kPlfDots});
  const manifest = {
    format: 'plavis-stimulus-set/1',
    source: 'tests/browser/make-experiment.js: ffmpeg lavfi colour + sine, not speech',
    frame_size: [384, 576],
    files: rows,
    crossfade: {mp4: {file: 'crossfade-natural-plf.mp4', token: 'aba', from: 'natural', to: 'plf'}},
  };
  fs.writeFileSync(path.join(setDir, 'manifest.json'), JSON.stringify(manifest, null, 2) + '\n');
  const design = {
    name: 'browser-test',
    stimulus_set: 'stimuli',
    container: 'mp4',
    language: 'fr',
    seed: 20050704,
    order: 'fixed',
    no_repeat_consecutive: true,
    break_every: 2,
    responses: kResponses,
    sessions: [
      {name: 'nil', condition: 'nil', practice: 1, instructions: 'instructions_nil'},
      {
        name: 'plf',
        condition: 'plf',
        practice: 1,
        instructions: 'instructions_plf',
        pre_video: 'crossfade-natural-plf.mp4',
        warning: 'warning_plf'
      },
    ],
  };
  fs.writeFileSync(path.join(dir, 'experiment.json'), JSON.stringify(design, null, 2) + '\n');
  return {design, rows, durationS: Math.max(...rows.map((r) => r.video_duration_s))};
}

module.exports = {makeExperiment};

if (require.main === module) {
  const dir = process.argv[2];
  if (!dir) {
    process.stderr.write('usage: node make-experiment.js DIR\n');
    process.exit(2);
  }
  fs.mkdirSync(dir, {recursive: true});
  makeExperiment(path.resolve(dir));
  process.stderr.write(`experiment written to ${dir}\n`);
}
