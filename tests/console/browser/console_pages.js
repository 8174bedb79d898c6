// Drives headless Chromium (Debian's /usr/bin/chromium) through pmf-console's
// pages with puppeteer-core, and prints one JSON line of what a person would
// see. console_browser_test.cc runs it and asserts on that line; screenshots
// go where --screenshot says.
//   node console_pages.js --url URL --check live --stream ID --screenshot FILE
//   node console_pages.js --url URL --check gallery --name NAME --screenshot FILE
//   node console_pages.js --url URL --check login --token TOKEN
// NODE_PATH must hold puppeteer-core (scripts/setup: <cache>/puppeteer/node_modules).
'use strict';

const puppeteer = require('puppeteer-core');

// [ms] how long a page may take to show what is expected: the live page
// refreshes 4 times a second and lists streams every second.
const kWaitMs = 20000;

function parseArgs(argv) {
  const args = {};
  for (let i = 0; i < argv.length; i += 2) args[argv[i].replace(/^--/, '')] = argv[i + 1];
  return args;
}

// The live page: the stream's card once it lists >= 2 people, each person's
// track id and box, and whether the canvas has the track's colour on the
// box's left edge (the box is drawn over the frame).
async function checkLive(page, args) {
  await page.goto(`${args.url}/#live`);
  const card = `.stream[data-stream-id="${args.stream}"]`;
  await page.waitForFunction((selector) => {
    const node = document.querySelector(selector);
    return node && node.querySelectorAll('li.person').length >= 2;
  }, {timeout: kWaitMs}, card);
  // One frame's people and canvas, read in one go between two refreshes.
  const seen = await page.$eval(card, (node) => {
    const canvas = node.querySelector('canvas');
    const g = canvas.getContext('2d');
    const people = [...node.querySelectorAll('li.person')].map((li) => {
      const [x, y, w, h] = li.dataset.box.split(',').map(Number);
      g.fillStyle = li.dataset.color;  // the canvas's own "#rrggbb" of the track colour
      const want = g.fillStyle.match(/[0-9a-f]{2}/g).map((hex) => parseInt(hex, 16));
      // The 2 px stroke is centred on the edge; look 2 px either side.
      const strip = g.getImageData(Math.max(0, Math.round(x) - 2), Math.round(y + h / 2), 5, 1).data;
      let boxDrawn = false;
      for (let i = 0; i < strip.length; i += 4) {
        const off = Math.abs(strip[i] - want[0]) + Math.abs(strip[i + 1] - want[1]) +
            Math.abs(strip[i + 2] - want[2]);
        if (off < 60) boxDrawn = true;
      }
      return {track_id: li.dataset.trackId, label: li.textContent, box_drawn: boxDrawn};
    });
    return {frame_number: Number(node.dataset.frameNumber), canvas_width: canvas.width,
      canvas_height: canvas.height, people};
  });
  if (args.screenshot) await page.screenshot({path: args.screenshot, fullPage: true});
  return seen;
}

// The gallery: the face named NAME with its thumbnail loaded; then Forget,
// the confirmation accepted, and the row gone.
async function checkGallery(page, args) {
  await page.goto(`${args.url}/#gallery`);
  const row = `tr.face[data-name="${args.name}"]`;
  await page.waitForSelector(row, {timeout: kWaitMs});
  await page.waitForFunction((selector) => {
    const img = document.querySelector(`${selector} img.thumbnail`);
    return img && img.complete;
  }, {timeout: kWaitMs}, row);
  const shown = await page.$eval(row, (node) => ({
    name: node.querySelector('.name').textContent,
    thumbnail_width: node.querySelector('img.thumbnail').naturalWidth,
  }));
  if (args.screenshot) await page.screenshot({path: args.screenshot, fullPage: true});
  let dialog = '';
  page.on('dialog', async (box) => {
    dialog = box.message();
    await box.accept();
  });
  await page.click(`${row} button.forget`);
  await page.waitForFunction((selector) => !document.querySelector(selector),
      {timeout: kWaitMs}, row);
  return {...shown, confirmation: dialog, removed: true};
}

// A console with a token: the login page first, the console after the token.
async function checkLogin(page, args) {
  const first = await page.goto(`${args.url}/`);
  const status = first.status();
  const loginShown = (await page.$('#login-form')) !== null;
  await page.type('#login-token', args.token);
  await Promise.all([page.waitForNavigation(), page.click('#login-submit')]);
  await page.waitForSelector('nav a[data-page="gallery"]', {timeout: kWaitMs});
  return {first_status: status, login_shown: loginShown, console_shown: true};
}

async function main() {
  const args = parseArgs(process.argv.slice(2));
  const browser = await puppeteer.launch({
    executablePath: process.env.PMF_CHROMIUM || '/usr/bin/chromium',
    headless: true,
    // As root (CI) Chromium's sandbox cannot start; no GPU on these machines.
    args: ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage'],
    defaultViewport: {width: 1280, height: 900},
  });
  try {
    const page = await browser.newPage();
    const errors = [];
    page.on('pageerror', (error) => errors.push(String(error)));
    const checks = {live: checkLive, gallery: checkGallery, login: checkLogin};
    if (!checks[args.check]) throw new Error(`unknown --check ${args.check}`);
    const result = await checks[args.check](page, args);
    console.log(JSON.stringify({...result, page_errors: errors}));
  } finally {
    await browser.close();
  }
}

main().catch((error) => {
  console.error(`console_pages.js: ${error.stack || error}`);
  process.exit(1);
});
