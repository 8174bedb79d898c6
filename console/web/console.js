// The pmf console's pages (docs/console.md): one script, no framework, no
// build step. Every call goes to pmf-console's own /api/ (console_api.cc),
// which asks pmf-server with the console's credentials.
'use strict';

// [ms] between two frames of a live stream: 4 fps, what pmf-console asks
// WatchStreams for by default (--watch-fps).
const kFramePeriodMs = 250;
// [ms] between two looks at the list of streams, the tracks and the timeline.
const kListPeriodMs = 1000;

const $ = (id) => document.getElementById(id);

// GET or POST /api/...; resolves to the parsed JSON, rejects with the
// server's own message ("NOT_FOUND: ...").
async function api(path, options = {}) {
  const init = {method: options.method || 'GET', headers: {}};
  if (init.method !== 'GET') {
    init.headers['X-Pmf-Console'] = '1';  // access_guard.h: changes come from these pages only
    if (options.body !== undefined) {
      init.headers['Content-Type'] = 'application/json';
      init.body = JSON.stringify(options.body);
    }
  }
  const reply = await fetch(path, init);
  if (reply.status === 401) location.reload();  // the token cookie went: the login page
  const json = await reply.json().catch(() => ({error: `HTTP ${reply.status}`}));
  if (!reply.ok) throw new Error(json.error || `HTTP ${reply.status}`);
  return json;
}

function showError(error) {
  $('error').textContent = error ? String(error.message || error) : '';
  $('error').hidden = !error;
}

function element(tag, attributes = {}, children = []) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attributes)) {
    if (key === 'text') node.textContent = value;
    else node.setAttribute(key, value);
  }
  for (const child of children) node.append(child);
  return node;
}

const enc = encodeURIComponent;
// "POSTURE_STANDING" -> "standing"
const word = (value, prefix) => (value || '').replace(prefix, '').toLowerCase().replace('_', ' ');
const shortId = (id) => (id || '').slice(0, 4);
const when = (timestamp) => (timestamp ? new Date(timestamp).toLocaleString() : '');

// The same colour for the same track on every frame and page.
function trackColor(trackId) {
  let hash = 0;
  for (const c of trackId || '') hash = (hash * 31 + c.charCodeAt(0)) >>> 0;
  return `hsl(${hash % 360}, 85%, 60%)`;
}

// "3f2b Ada standing z2 wave @": what the box's tag and the list say.
function personLabel(person) {
  const parts = [person.track_id ? shortId(person.track_id) : '?'];
  if (person.face) parts.push(person.face.name || `?${shortId(person.face.identity_id)}`);
  const posture = word(person.posture, 'POSTURE_');
  if (posture && posture !== 'unspecified') parts.push(posture);
  if (person.zone > 0) parts.push(`z${person.zone}`);
  if (person.waving) parts.push('wave');
  if (person.attention && person.attention.attending) parts.push('@');
  return parts.join(' ');
}

// ---- Live -------------------------------------------------------------

const liveStreams = new Map();  // stream id -> {card, canvas, list, busy, shown}

function liveCard(streamId) {
  if (liveStreams.has(streamId)) return liveStreams.get(streamId);
  const canvas = element('canvas', {width: 640, height: 480});
  const list = element('ul', {class: 'people', 'data-stream-id': streamId});
  const caption = element('span', {class: 'frame-caption'});
  const card = element('div', {class: 'stream', 'data-stream-id': streamId}, [
    element('h3', {}, [element('a', {href: `#tracks/${enc(streamId)}`, text: streamId}), ' ',
      caption]),
    canvas, list]);
  $('live-streams').append(card);
  const entry = {card, canvas, list, caption, busy: false, shown: 0};
  liveStreams.set(streamId, entry);
  return entry;
}

// Draws the frame's JPEG and, over it, each person's box and tag. People's
// coordinates are the full image's pixels: scaled by jpeg_width / image_width.
// [canvas px / image px] of a frame: its JPEG is the image downscaled.
function frameScale(frame) {
  const analysis = frame.analysis || {};
  return analysis.image_width && frame.jpeg_width ? frame.jpeg_width / analysis.image_width : 1;
}

function drawFrame(entry, frame, image) {
  const analysis = frame.analysis || {};
  const canvas = entry.canvas;
  canvas.width = frame.jpeg_width || analysis.image_width || 640;
  canvas.height = frame.jpeg_height || analysis.image_height || 480;
  const g = canvas.getContext('2d');
  if (image) g.drawImage(image, 0, 0, canvas.width, canvas.height);
  const scale = frameScale(frame);
  const font = Math.max(11, Math.round(canvas.width / 50));
  g.font = `${font}px system-ui, sans-serif`;
  g.lineWidth = 2;
  for (const person of analysis.people || []) {
    const box = person.bbox || {};
    const color = trackColor(person.track_id);
    g.strokeStyle = color;
    g.strokeRect(box.x * scale, box.y * scale, box.width * scale, box.height * scale);
    const text = personLabel(person);
    const y = Math.max(font + 2, box.y * scale - 3);
    g.fillStyle = 'rgba(0, 0, 0, 0.6)';
    g.fillRect(box.x * scale, y - font, g.measureText(text).width + 6, font + 4);
    g.fillStyle = color;
    g.fillText(text, box.x * scale + 3, y);
  }
}

// The drawn people as DOM elements too: a screen reader and a test read
// them, with each box in canvas pixels.
function listPeople(entry, frame) {
  const people = (frame.analysis && frame.analysis.people) || [];
  const scale = frameScale(frame);
  const boxOf = (box = {}) =>
    [box.x, box.y, box.width, box.height].map((v) => ((v || 0) * scale).toFixed(1)).join(',');
  entry.list.replaceChildren(...people.map((person) => element('li', {
    class: 'person',
    'data-track-id': person.track_id || '',
    'data-name': (person.face && person.face.name) || '',
    'data-box': boxOf(person.bbox),
    'data-color': trackColor(person.track_id),
  }, [element('span', {class: 'swatch', style: `background:${trackColor(person.track_id)}`}),
    personLabel(person)])));
  entry.caption.textContent = `frame ${frame.frame_number}, ${people.length} people` +
      (frame.dropped_frames ? `, ${frame.dropped_frames} dropped` : '');
  entry.card.setAttribute('data-frame-number', frame.frame_number);
}

async function refreshStream(streamId) {
  const entry = liveCard(streamId);
  if (entry.busy) return;
  entry.busy = true;
  try {
    const frame = await api(`/api/streams/${enc(streamId)}/frame`);
    if (frame.frame_number !== entry.shown) {
      let image = null;
      if (frame.jpeg) {
        image = new Image();
        image.src = `data:image/jpeg;base64,${frame.jpeg}`;
        await image.decode();
      }
      drawFrame(entry, frame, image);
      listPeople(entry, frame);
      entry.shown = frame.frame_number;
    }
  } catch (error) {
    entry.caption.textContent = String(error.message || error);
  } finally {
    entry.busy = false;
  }
}

let liveIds = [];
async function refreshStreamList() {
  const listed = await api('/api/streams');
  liveIds = listed.streams.filter((s) => s.frame_number > 0).map((s) => s.summary.stream_id);
  $('live-empty').hidden = liveIds.length > 0;
  return listed;
}

// ---- Tracks -----------------------------------------------------------

async function showTracks(streamId) {
  const listed = await api('/api/streams');
  const select = $('tracks-stream');
  const ids = listed.streams.map((s) => s.summary.stream_id);
  if (!streamId) streamId = select.value || ids[0] || '';
  select.replaceChildren(...ids.map((id) => element('option', {value: id, text: id})));
  select.value = streamId;
  if (!streamId) return;
  const [tracks, timeline] = await Promise.all([
    api(`/api/streams/${enc(streamId)}/tracks`), api(`/api/streams/${enc(streamId)}/events`)]);
  $('tracks-table').tBodies[0].replaceChildren(...tracks.people.map((track) => {
    const seen = track.last_seen_as || {};
    const cells = [shortId(track.track_id), word(track.role, 'TRACK_ROLE_'),
      (seen.face && seen.face.name) || '', word(seen.posture, 'POSTURE_'), seen.zone || '',
      seen.attention && seen.attention.attending ? 'yes' : '', seen.waving ? 'yes' : '',
      seen.position ? seen.position.distance.toFixed(1) : '', when(track.first_seen),
      when(track.last_seen), track.weight.toFixed(1), track.forget_score.toFixed(2)];
    return element('tr', {class: 'track', 'data-track-id': track.track_id},
        cells.map((text) => element('td', {text: String(text)})));
  }));
  $('tracks-timeline').replaceChildren(...timeline.events.slice().reverse().map((event) =>
    element('li', {class: 'event', 'data-track-id': event.track_id,
      text: `${when(event.timestamp)}  ${shortId(event.track_id)} ` +
          `${word(event.kind, 'SOCIAL_EVENT_')}${event.zone ? ` z${event.zone}` : ''}`})));
}

// ---- Gallery ----------------------------------------------------------

async function showGallery() {
  const listed = await api('/api/faces');
  $('gallery-table').tBodies[0].replaceChildren(...listed.faces.map((face) => {
    const id = face.identity_id;
    const rename = element('button', {class: 'rename', text: 'Rename'});
    rename.onclick = async () => {
      const name = prompt(`New name for ${face.name || id}:`, face.name);
      if (name === null) return;
      await api(`/api/faces/${enc(id)}/rename`, {method: 'POST', body: {name}})
          .then(() => showError(null), showError);
      await showGallery().catch(showError);
    };
    const forget = element('button', {class: 'forget', text: 'Forget'});
    forget.onclick = async () => {
      if (!confirm(`Forget ${face.name || id}? Every embedding and crop of this face is deleted.`)) {
        return;
      }
      await api(`/api/faces/${enc(id)}/forget`, {method: 'POST'})
          .then(() => showError(null), showError);
      await showGallery().catch(showError);
    };
    const thumbnail = element('img', {class: 'thumbnail', alt: face.name || id,
      src: `/api/faces/${enc(id)}/thumbnail.jpg`});
    return element('tr', {class: 'face', 'data-identity-id': id, 'data-name': face.name}, [
      element('td', {}, [thumbnail]), element('td', {class: 'name', text: face.name || '(unnamed)'}),
      element('td', {text: when(face.last_seen)}), element('td', {text: face.num_embeddings}),
      element('td', {text: face.auto_learned ? 'automatically' : 'LearnFace'}),
      element('td', {}, [rename, ' ', forget])]);
  }));
}

// ---- Targets ----------------------------------------------------------

async function showTargets() {
  const listed = await api('/api/targets');
  $('targets-table').tBodies[0].replaceChildren(...listed.models.map((model) =>
    element('tr', {class: 'target', 'data-model-id': model.model_id},
        [shortId(model.model_id), model.name, model.num_frames_received, model.num_model_images,
          model.num_representatives, when(model.created)]
            .map((text) => element('td', {text: String(text)})))));
}

// ---- Pages and timers -------------------------------------------------

function currentPage() {
  const [page, ...rest] = location.hash.replace(/^#/, '').split('/');
  return {page: page || 'live', arg: decodeURIComponent(rest.join('/'))};
}

async function showPage() {
  const {page, arg} = currentPage();
  for (const section of document.querySelectorAll('.page')) {
    section.hidden = section.id !== `page-${page}`;
  }
  for (const link of document.querySelectorAll('nav a')) {
    link.classList.toggle('current', link.dataset.page === page);
  }
  try {
    if (page === 'tracks') await showTracks(arg);
    if (page === 'gallery') await showGallery();
    if (page === 'targets') await showTargets();
    if (page === 'live') await refreshStreamList();
    showError(null);
  } catch (error) {
    showError(error);
  }
}

async function refreshStatus() {
  const status = await api('/api/status');
  $('watch-state').textContent = status.watching ? `watching ${status.server}` :
      `not watching ${status.server}${status.watch_error ? `: ${status.watch_error}` : ''}`;
}

window.addEventListener('hashchange', showPage);
$('tracks-stream').addEventListener('change', (event) => {
  location.hash = `#tracks/${enc(event.target.value)}`;
});
setInterval(() => {
  if (currentPage().page === 'live') for (const id of liveIds) refreshStream(id);
}, kFramePeriodMs);
setInterval(() => {
  refreshStatus().catch(showError);
  const {page, arg} = currentPage();
  if (page === 'live') refreshStreamList().then(() => showError(null), showError);
  if (page === 'tracks') showTracks(arg).catch(showError);
}, kListPeriodMs);
refreshStatus().catch(showError);
showPage();
