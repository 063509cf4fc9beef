// The participant page of `plavis serve` (docs/EXPERIMENT-PAGE.md). Plain JS, no build
// step. It speaks the HTTP API of /work/briefs/experiment-contract.md (docs/EXPERIMENT-PAGE.md
// repeats what the page relies on) and nothing else.
'use strict';

(() => {
  // Named defaults of the page's behaviour; the reasons are in docs/EXPERIMENT-PAGE.md.
  const kOptions = {
    preloadAhead: 3,          // stimuli fetched ahead of the current one (the server's "preload")
    stallReportMs: 2000,      // a 'waiting' longer than this is reported as a stall
    retryFirstMs: 250,        // first delay before re-sending a request that failed
    retryMaxMs: 4000,         // the delay doubles up to this
    requestTimeoutMs: 10000,  // a request without an answer by then counts as a network error
    storageKey: 'plavis.token',  // localStorage key, suffixed with the experiment's name
  };

  const $ = (id) => document.getElementById(id);
  const el = {
    app: $('app'),
    start: $('screen-start'),
    startButton: $('start-button'),
    tokenInput: $('token-input'),
    startError: $('start-error'),
    message: $('screen-message'),
    messageTitle: $('message-title'),
    messageText: $('message-text'),
    messageWarning: $('message-warning'),
    messageContinue: $('message-continue'),
    trial: $('screen-trial'),
    practiceBadge: $('practice-badge'),
    preVideoTitle: $('pre-video-title'),
    preVideoContinue: $('pre-video-continue'),
    video: $('video'),
    loading: $('loading'),
    playFailed: $('play-failed'),
    replayButton: $('replay-button'),
    responses: $('responses'),
    responseButtons: $('response-buttons'),
    progress: $('progress'),
    progressFill: $('progress-fill'),
    progressText: $('progress-text'),
    tokenNote: $('token-note'),
    status: $('status'),
  };

  const state = {
    design: null,  // GET /api/design
    language: 'fr',
    strings: {},
    token: null,
    responses: [],  // [{label, key, text?}]: label = the code logged, text = what is shown
    answerable: false,
    resolveAnswer: null,
  };

  // ---------------------------------------------------------------- small helpers

  const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

  // performance.now() time → ISO 8601 UTC with ms (contract: presented_at / answered_at).
  const isoFromPerf = (t) => new Date(performance.timeOrigin + t).toISOString();

  function s(key, values) {
    let text = state.strings[key];
    if (typeof text !== 'string') text = key;
    if (values) {
      for (const [name, value] of Object.entries(values)) {
        text = text.split('{' + name + '}').join(String(value));
      }
    }
    return text;
  }

  // Session texts arrive as text; a design that passes a string key instead is resolved here.
  const textOrKey = (value) =>
      typeof value === 'string' && typeof state.strings[value] === 'string' ? state.strings[value] :
                                                                              value;

  function applyStrings() {
    document.documentElement.lang = state.language;
    for (const node of document.querySelectorAll('[data-s]')) node.textContent = s(node.dataset.s);
    for (const node of document.querySelectorAll('[data-s-label]')) {
      node.setAttribute('aria-label', s(node.dataset.sLabel));
    }
    document.title = s('title');
  }

  function setStatus(text) {
    el.status.textContent = text || '';
  }

  function showScreen(name) {
    for (const screen of [el.start, el.message, el.trial]) {
      screen.hidden = screen.id !== 'screen-' + name;
    }
    el.app.dataset.screen = name;
  }

  class HttpError extends Error {
    constructor(status, body) {
      super((body && body.error) || 'HTTP ' + status);
      this.status = status;
      this.body = body;
    }
  }

  // One request; network failures and timeouts throw TypeError-like errors (retryable), HTTP
  // errors throw HttpError. `body` is sent verbatim so that a retry sends the SAME bytes.
  async function request(method, path, body) {
    const headers = {};
    if (state.token) headers['Authorization'] = 'Bearer ' + state.token;
    if (body !== undefined) headers['Content-Type'] = 'application/json';
    const controller = new AbortController();
    const timer = setTimeout(() => controller.abort(), kOptions.requestTimeoutMs);
    let response;
    try {
      response =
          await fetch(path, {method, headers, body, signal: controller.signal, cache: 'no-store'});
    } finally {
      clearTimeout(timer);
    }
    if (response.status === 204) return null;
    const text = await response.text();
    let json = null;
    try {
      json = text ? JSON.parse(text) : null;
    } catch (e) {
      json = {error: text};
    }
    if (!response.ok) throw new HttpError(response.status, json);
    return json;
  }

  const isRetryable = (error) => !(error instanceof HttpError) || error.status >= 500 ||
      error.status === 408 || error.status === 429;

  // Re-sends until an answer that is not a network error / 5xx; the same body every time (the
  // server is idempotent on (participant, session, trial, response)).
  async function requestWithRetry(method, path, body) {
    let delay = kOptions.retryFirstMs;
    for (let attempt = 0;; ++attempt) {
      try {
        const result = await request(method, path, body);
        if (attempt > 0) setStatus('');
        return result;
      } catch (error) {
        if (!isRetryable(error)) throw error;
        setStatus(s('retrying'));
        await sleep(delay);
        delay = Math.min(delay * 2, kOptions.retryMaxMs);
      }
    }
  }

  // Events (contract: POST /api/events) are best effort: a few tries, never blocking the trial.
  function logEvent(kind, detail) {
    if (!state.token) return;
    const body = JSON.stringify({kind, detail: String(detail), at: new Date().toISOString()});
    (async () => {
      for (let attempt = 0; attempt < 3; ++attempt) {
        try {
          await request('POST', '/api/events', body);
          return;
        } catch (error) {
          if (!isRetryable(error)) return;
          await sleep(kOptions.retryFirstMs * (attempt + 1));
        }
      }
    })();
  }

  // ---------------------------------------------------------------- stimuli as Blob URLs

  // url → {promise: Promise<objectURL>, objectUrl}. Stimuli are fetched whole and played from
  // memory, so a trial never waits on the network once it has started.
  const blobs = new Map();

  function preload(url) {
    let entry = blobs.get(url);
    if (entry) return entry.promise;
    entry = {objectUrl: null, promise: null};
    entry.promise = (async () => {
      let delay = kOptions.retryFirstMs;
      for (;;) {
        try {
          const headers = state.token ? {Authorization: 'Bearer ' + state.token} : {};
          const response = await fetch(url, {headers});
          if (!response.ok) throw new HttpError(response.status, null);
          const blob = await response.blob();
          entry.objectUrl = URL.createObjectURL(blob);
          return entry.objectUrl;
        } catch (error) {
          if (error instanceof HttpError && error.status < 500) {
            logEvent('error', 'stimulus ' + url + ': HTTP ' + error.status);
            blobs.delete(url);
            throw error;
          }
          await sleep(delay);
          delay = Math.min(delay * 2, kOptions.retryMaxMs);
        }
      }
    })();
    blobs.set(url, entry);
    return entry.promise;
  }

  function forget(url) {
    const entry = blobs.get(url);
    if (!entry) return;
    if (entry.objectUrl) URL.revokeObjectURL(entry.objectUrl);
    blobs.delete(url);
  }

  // Keeps the wanted URLs (current + ahead), revokes the rest.
  function keepOnly(wanted) {
    for (const url of [...blobs.keys()]) {
      if (!wanted.has(url)) forget(url);
    }
  }

  // ---------------------------------------------------------------- audio unlock

  // A short silent WAV played on THE video element inside the start button's click: browsers
  // allow later unmuted playback on an element (and page) that played during a user gesture.
  function silentWavUrl() {
    const rate = 8000;
    const samples = 800;  // 0.1 s
    const buffer = new ArrayBuffer(44 + samples * 2);
    const view = new DataView(buffer);
    const ascii = (offset, text) => {
      for (let i = 0; i < text.length; ++i) view.setUint8(offset + i, text.charCodeAt(i));
    };
    ascii(0, 'RIFF');
    view.setUint32(4, 36 + samples * 2, true);
    ascii(8, 'WAVEfmt ');
    view.setUint32(16, 16, true);
    view.setUint16(20, 1, true);  // PCM
    view.setUint16(22, 1, true);  // mono
    view.setUint32(24, rate, true);
    view.setUint32(28, rate * 2, true);  // byte rate
    view.setUint16(32, 2, true);         // block align
    view.setUint16(34, 16, true);        // bits
    ascii(36, 'data');
    view.setUint32(40, samples * 2, true);
    return URL.createObjectURL(new Blob([buffer], {type: 'audio/wav'}));
  }

  function unlockAudio() {
    const url = silentWavUrl();
    el.video.src = url;
    const played = el.video.play();
    if (played && played.catch) {
      played.catch((error) => logEvent('error', 'audio unlock: ' + error.name));
    }
    setTimeout(() => URL.revokeObjectURL(url), 5000);
  }

  // ---------------------------------------------------------------- playback

  // Plays `url` (a Blob URL) in the one <video> element. Resolves when playback has ended, with
  // the time of the first presented frame (performance.now() clock): requestVideoFrameCallback's
  // expectedDisplayTime where available, else the 'playing' event. Reports stalls and errors.
  function playVideo(url, what) {
    const video = el.video;
    return new Promise((resolve, reject) => {
      let firstFrame = null;
      let firstFrameSource = null;
      let stallTimer = null;
      const useFrameCallback = typeof video.requestVideoFrameCallback === 'function';

      const clearStall = () => {
        if (stallTimer !== null) clearTimeout(stallTimer);
        stallTimer = null;
      };
      let settled = false;
      const cleanup = () => {
        settled = true;
        clearStall();
        video.removeEventListener('playing', onPlaying);
        video.removeEventListener('waiting', onWaiting);
        video.removeEventListener('ended', onEnded);
        video.removeEventListener('error', onError);
      };
      const onPlaying = () => {
        clearStall();
        if (firstFrame === null && !useFrameCallback) {
          firstFrame = performance.now();
          firstFrameSource = 'playing';
        }
      };
      const onWaiting = () => {
        clearStall();
        const at = video.currentTime;
        stallTimer = setTimeout(() => {
          logEvent(
              'stall',
              what + ': waiting > ' + kOptions.stallReportMs + ' ms at ' + at.toFixed(3) + ' s');
        }, kOptions.stallReportMs);
      };
      const onEnded = () => {
        cleanup();
        if (firstFrame === null) {  // a frame callback that never came (should not happen)
          firstFrame = performance.now() - video.duration * 1000;
          firstFrameSource = 'ended-minus-duration';
          logEvent('error', what + ': no first-frame time, estimated from the duration');
        }
        resolve({firstFrame, firstFrameSource});
      };
      const onError = () => {
        cleanup();
        const error = video.error;
        const detail = what + ': MediaError ' + (error ? error.code + ' ' + error.message : '?');
        logEvent('error', detail);
        reject(new Error(detail));
      };

      video.addEventListener('playing', onPlaying);
      video.addEventListener('waiting', onWaiting);
      video.addEventListener('ended', onEnded);
      video.addEventListener('error', onError);
      video.muted = false;
      video.src = url;
      if (useFrameCallback) {
        video.requestVideoFrameCallback((now, metadata) => {
          firstFrame =
              metadata && metadata.expectedDisplayTime ? metadata.expectedDisplayTime : now;
          firstFrameSource = 'requestVideoFrameCallback';
        });
      }
      const played = video.play();
      if (played && played.catch) {
        played.catch((error) => {
          // A source that cannot be decoded also fires 'error' (reported there, with its code);
          // AbortError means another load superseded this one.
          if (settled || error.name === 'AbortError' || error.name === 'NotSupportedError') return;
          cleanup();
          logEvent('error', what + ': play() refused: ' + error.name + ' ' + error.message);
          reject(error);
        });
      }
    });
  }

  // Loads (with the loading overlay while not yet in memory) and plays; on failure shows the
  // play_failed overlay and waits for the participant to ask for another try.
  async function loadAndPlay(url, what) {
    for (;;) {
      el.playFailed.hidden = true;
      const entry = blobs.get(url);
      if (!entry || !entry.objectUrl) {
        el.loading.hidden = false;
        setStatus(s('loading'));
      }
      try {
        const objectUrl = await preload(url);
        el.loading.hidden = true;
        setStatus('');
        return await playVideo(objectUrl, what);
      } catch (error) {
        el.loading.hidden = true;
        forget(url);  // re-fetch on the next try: the bytes in memory may be what failed
        el.playFailed.hidden = false;
        setStatus(s('play_failed'));
        el.replayButton.focus();
        await new Promise((resolve) => {
          el.replayButton.addEventListener('click', resolve, {once: true});
        });
      }
    }
  }

  // ---------------------------------------------------------------- screens

  function showMessage(title, paragraphs, warning) {
    showScreen('message');
    el.messageTitle.textContent = title;
    el.messageText.replaceChildren();
    for (const text of paragraphs) {
      if (!text) continue;
      const p = document.createElement('p');
      p.textContent = text;
      el.messageText.append(p);
    }
    el.messageWarning.hidden = !warning;
    el.messageWarning.textContent = warning || '';
    el.messageContinue.hidden = false;
    el.messageContinue.focus();
    return new Promise((resolve) => {
      el.messageContinue.addEventListener('click', resolve, {once: true});
    });
  }

  function updateProgress(progress) {
    if (!progress || typeof progress.total !== 'number') return;
    el.progress.hidden = false;
    const fraction = progress.total > 0 ? progress.done / progress.total : 0;
    el.progressFill.style.width = (100 * fraction).toFixed(2) + '%';
    el.progress.setAttribute('aria-valuemax', String(progress.total));
    el.progress.setAttribute('aria-valuenow', String(progress.done));
    const text = s('progress', {done: progress.done, total: progress.total});
    el.progress.setAttribute('aria-valuetext', text);
    el.progressText.textContent = text;
  }

  // What a button shows: the design's text (a key of the strings is looked up, so that a design
  // can word a button per language), else the code itself (designs from before texts existed).
  const displayText = (response) => textOrKey(response.text) || response.label;

  function buildButtons() {
    el.responseButtons.replaceChildren();
    const count = state.responses.length;
    // Buttons per row: all in one row up to 10, else two rows; half of them in narrow layouts.
    const half = Math.ceil(count / 2);
    el.responseButtons.style.setProperty('--per-row', String(count <= 10 ? count : half));
    el.responseButtons.style.setProperty('--per-row-narrow', String(half));
    for (const response of state.responses) {
      const button = document.createElement('button');
      button.type = 'button';
      button.className = 'response';
      button.dataset.response = response.label;
      button.disabled = true;
      if (response.key) button.setAttribute('aria-keyshortcuts', response.key);
      const label = document.createElement('span');
      label.className = 'label';
      label.textContent = displayText(response);
      button.append(label);
      if (response.key) {
        const kbd = document.createElement('kbd');
        kbd.textContent = response.key;
        // A key that repeats the text ("j" under « j ») is not read out twice: the button's name
        // is its text, and aria-keyshortcuts carries the key.
        if (response.key.toLowerCase() === label.textContent.toLowerCase()) {
          kbd.setAttribute('aria-hidden', 'true');
        }
        button.append(kbd);
      }
      button.addEventListener('click', (event) => answer(response.label, button, event.timeStamp));
      el.responseButtons.append(button);
    }
  }

  function setButtonsEnabled(enabled) {
    state.answerable = enabled;
    el.responses.setAttribute('aria-disabled', String(!enabled));
    for (const button of el.responseButtons.children) {
      button.disabled = !enabled;
      if (enabled) button.classList.remove('chosen');
    }
  }

  // `at`: the input event's timeStamp (the performance.now() clock), the moment of the click or
  // key press itself: on a busy machine the handler may run later than that.
  function answer(label, button, at = performance.now()) {
    if (!state.answerable || !state.resolveAnswer) return;
    setButtonsEnabled(false);  // a second click (double click) finds the buttons disabled
    if (button) button.classList.add('chosen');
    const resolve = state.resolveAnswer;
    state.resolveAnswer = null;
    resolve({label, at});
  }

  document.addEventListener('keydown', (event) => {
    if (!state.answerable || event.ctrlKey || event.metaKey || event.altKey) return;
    if (event.target instanceof HTMLInputElement) return;
    let match = state.responses.find((r) => r.key === event.key);
    if (!match) {
      match = state.responses.find((r) => r.key && r.key.toLowerCase() === event.key.toLowerCase());
    }
    if (!match) return;
    event.preventDefault();
    const button = [...el.responseButtons.children].find((b) => b.dataset.response === match.label);
    answer(match.label, button, event.timeStamp);
  });

  document.addEventListener('visibilitychange', () => {
    logEvent('visibility', document.visibilityState);
  });

  // ---------------------------------------------------------------- the session loop

  async function sessionStart(trial) {
    const start = trial.session_start;
    await showMessage(
        s('instructions_title'), [textOrKey(start.instructions)], textOrKey(start.warning));
    if (start.pre_video) {
      showScreen('trial');
      el.practiceBadge.hidden = true;
      el.responses.hidden = true;
      el.preVideoTitle.hidden = false;
      el.preVideoContinue.hidden = true;
      await loadAndPlay(start.pre_video, 'pre_video ' + start.pre_video);
      el.preVideoContinue.hidden = false;
      el.preVideoContinue.focus();
      await new Promise((resolve) => {
        el.preVideoContinue.addEventListener('click', resolve, {once: true});
      });
      el.preVideoContinue.hidden = true;
      el.preVideoTitle.hidden = true;
    }
  }

  // The size the video is shown at (CSS px), in which window: it differs between participants'
  // screens, which an analysis may want to know. An event "layout" the first time and whenever
  // it changed since the last trial (a resized window, a phone turned).
  let lastLayout = '';
  function reportLayout() {
    const box = el.video.getBoundingClientRect();
    const detail = `video ${Math.round(box.width)}x${Math.round(box.height)} in window ` +
        `${window.innerWidth}x${window.innerHeight} at ${window.devicePixelRatio} dppx`;
    if (detail === lastLayout) return;
    lastLayout = detail;
    logEvent('layout', detail);
  }

  async function runTrial(trial) {
    showScreen('trial');
    el.app.dataset.session = trial.session;
    el.app.dataset.trial = String(trial.trial);
    el.responses.hidden = false;
    el.preVideoTitle.hidden = true;
    el.practiceBadge.hidden = !trial.practice;
    setButtonsEnabled(false);

    const answered = new Promise((resolve) => {
      state.resolveAnswer = resolve;
    });
    const played = await loadAndPlay(trial.stimulus_url, trial.stimulus);
    setButtonsEnabled(true);
    reportLayout();
    el.app.dataset.answerable = 'true';
    el.responses.focus();  // announces the group's label ("choose")
    setStatus('');
    // rt_ms counts from here: the buttons enabled and the page laid out for the answer (no input
    // is handled before this task ends).
    const enabledAt = performance.now();
    const {label, at} = await answered;
    el.app.dataset.answerable = 'false';

    const body = JSON.stringify({
      session: trial.session,
      trial: trial.trial,
      response: label,
      // (An input queued while the enabling task ran is stamped before its end: 0.)
      rt_ms: Math.round(Math.max(0, at - enabledAt) * 10) / 10,
      rt_first_frame_ms: Math.round((at - played.firstFrame) * 10) / 10,
      presented_at: isoFromPerf(played.firstFrame),
      answered_at: isoFromPerf(at),
    });
    try {
      await requestWithRetry('POST', '/api/responses', body);
    } catch (error) {
      // 409: answered already with another response (e.g. in another tab); 400: not the current
      // trial any more. The server is the reference: report it and ask it for the next trial.
      if (error instanceof HttpError && error.status === 401) throw error;
      logEvent(
          'error',
          'response ' + trial.session + '/' + trial.trial + ' refused: HTTP ' + error.status + ' ' +
              error.message);
    }
    const chosen = state.responses.find((r) => r.label === label);
    setStatus(s('answered', {response: chosen ? displayText(chosen) : label}));
  }

  async function runSession() {
    const shownStarts = new Set();
    for (;;) {
      const next = await requestWithRetry('GET', '/api/next');
      updateProgress(next.progress);
      if (next.done) {
        keepOnly(new Set());
        el.app.dataset.screen = 'done';
        showMessage(s('title'), [s('done')], null);
        el.messageContinue.hidden = true;
        el.messageTitle.focus();
        el.app.dataset.screen = 'done';
        setStatus(s('done'));
        return;
      }
      if (Array.isArray(next.responses) && state.responses.length === 0) {
        state.responses = next.responses;
        buildButtons();
      }
      const wanted = new Set([next.stimulus_url, ...(next.preload || [])]);
      if (next.session_start && next.session_start.pre_video) {
        wanted.add(next.session_start.pre_video);
      }
      keepOnly(wanted);
      if (next.session_start && next.session_start.pre_video) preload(next.session_start.pre_video);
      preload(next.stimulus_url);
      for (const url of (next.preload || []).slice(0, kOptions.preloadAhead)) preload(url);

      if (next.session_start && !shownStarts.has(next.session)) {
        shownStarts.add(next.session);
        await sessionStart(next);
      }
      if (next.break) await showMessage(s('break_title'), [s('break')], null);
      await runTrial(next);
    }
  }

  function storageKey() {
    return kOptions.storageKey + (state.design && state.design.name ? '.' + state.design.name : '');
  }

  // The idempotency key of this browser's pending participant creation: 128 random bits as
  // 32 hex digits, drawn once and kept (in memory, and in localStorage when it works) until the
  // creation has succeeded.
  let pendingCreationKey = null;
  function creationKey() {
    if (pendingCreationKey) return pendingCreationKey;
    try {
      pendingCreationKey = localStorage.getItem(storageKey() + '.create');
    } catch (e) { /* storage disabled */
    }
    if (!pendingCreationKey) {
      const bytes = new Uint8Array(16);
      crypto.getRandomValues(bytes);
      pendingCreationKey = Array.from(bytes, (b) => b.toString(16).padStart(2, '0')).join('');
      try {
        localStorage.setItem(storageKey() + '.create', pendingCreationKey);
      } catch (e) { /* storage disabled: the key lives as long as the page */
      }
    }
    return pendingCreationKey;
  }
  function forgetCreationKey() {
    pendingCreationKey = null;
    try {
      localStorage.removeItem(storageKey() + '.create');
    } catch (e) { /* storage disabled */
    }
  }

  async function begin() {
    el.startButton.disabled = true;
    el.startError.textContent = '';
    const typed = el.tokenInput.value.trim();
    try {
      let participant;
      if (typed) {
        try {
          participant =
              await requestWithRetry('POST', '/api/resume', JSON.stringify({token: typed}));
        } catch (error) {
          if (error instanceof HttpError && error.status < 500) {
            try {
              if (localStorage.getItem(storageKey()) === typed)
                localStorage.removeItem(storageKey());
            } catch (e) { /* storage disabled */
            }
            el.startError.textContent = s('resume_failed');
            el.tokenInput.focus();
            return;
          }
          throw error;
        }
      } else {
        // Retried like an answer: the creation carries an idempotency key drawn once (kept in
        // localStorage, so a reload after a lost answer reuses it too), and the server returns
        // the participant already created with it instead of a second one.
        try {
          participant = await requestWithRetry(
              'POST', '/api/participants',
              JSON.stringify({language: state.language, idempotency_key: creationKey()}));
        } catch (error) {
          if (error instanceof HttpError && error.status === 409) forgetCreationKey();
          throw error;
        }
      }
      state.token = participant.token;
      try {
        localStorage.setItem(storageKey(), participant.token);
      } catch (e) {
        // Storage may be disabled (private mode); the token on screen is the way back then.
      }
      forgetCreationKey();  // the next participant on this browser gets a key of their own
      const params = new URLSearchParams(location.search);
      if (!params.has('lang') && participant.language && participant.language !== state.language) {
        await loadStrings(participant.language);  // a resumed participant keeps their language
        buildButtons();  // texts that are string keys, in that language
      }
      el.tokenNote.textContent = s('token_note', {token: participant.token});
      el.tokenNote.hidden = false;
      el.app.dataset.participant = participant.participant;
      await runSession();
    } catch (error) {
      showScreen('start');
      el.startError.textContent = error instanceof HttpError && error.status === 401 ?
          s('resume_failed') :
          s('server_error');
      if (error instanceof HttpError && error.status === 401) {
        try {
          localStorage.removeItem(storageKey());
        } catch (e) { /* storage disabled */
        }
        el.tokenInput.value = '';
      }
      state.token = null;
    } finally {
      el.startButton.disabled = false;
    }
  }

  async function loadStrings(language) {
    state.strings =
        await requestWithRetry('GET', '/api/strings?language=' + encodeURIComponent(language));
    state.language = language;
    applyStrings();
  }

  async function init() {
    try {
      state.design = await requestWithRetry('GET', '/api/design');
    } catch (error) {
      // A server without /api/design: the default language is French and the buttons come
      // with the first /api/next that carries "responses" (docs/EXPERIMENT-PAGE.md).
      if (!(error instanceof HttpError) || error.status !== 404) throw error;
      state.design = {};
    }
    const params = new URLSearchParams(location.search);
    const languages = state.design.languages || [state.design.language || 'fr'];
    let language = params.get('lang') || state.design.language || 'fr';
    if (!languages.includes(language)) language = state.design.language || languages[0];
    await loadStrings(language);
    state.responses = state.design.responses || [];
    buildButtons();

    let stored = null;
    try {
      stored = localStorage.getItem(storageKey());
    } catch (e) { /* storage disabled */
    }
    if (stored && !params.has('new')) el.tokenInput.value = stored;

    el.startButton.addEventListener('click', () => {
      unlockAudio();  // synchronously, inside the user gesture
      begin();
    });
    showScreen('start');
    el.startButton.focus();
    el.app.dataset.ready = 'true';
  }

  init().catch((error) => {
    el.app.dataset.screen = 'error';
    setStatus('plavis: ' + error.message);
  });
})();
