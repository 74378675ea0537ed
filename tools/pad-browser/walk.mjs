// Drives the pad server's page in headless Chromium over the DevTools
// protocol, as a phone would be driven by fingers:
//   node tools/pad-browser/walk.mjs URL WALK.json
// 1. the scripted walk of WALK.json (tests/fixtures/pad_walk.json), each
//    step one Input.dispatchTouchEvent (several touch points), paced by
//    the steps' times;
// 2. a finger down, then the page reloaded (the socket goes: the server
//    must lift it);
// 3. a finger down, then a touch cancel;
// 4. the token refused (the address's token swapped for another, as on a
//    phone left open from the previous take): the page must end the
//    session and ask for the new code; then back to the real token;
// 5. Stop: the confirmation dismissed once, then confirmed; the server
//    (the Rust test) stops, and the page must say the session ended.
// Before the walk it dismisses the first-time overlay, and reads the
// recording indicator (the test sets the take recording) twice.
// Prints one JSON line at the end: {"done": true, "viewport": [w, h],
// "identifiers": [...], ...} (the Touch.identifier values the page saw,
// in order, and what the page showed). The Rust test `pad_browser` runs
// it and checks what the server handed out. Chromium: $CHROMIUM or
// /usr/bin/chromium (Debian's).
import { chromium } from "playwright-core";
import { mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";

const [url, walkPath] = process.argv.slice(2);
if (!url || !walkPath) {
  console.error("usage: node walk.mjs URL WALK.json");
  process.exit(2);
}
const steps = JSON.parse(readFileSync(walkPath, "utf8")).steps;
const W = 400;
const H = 800;
const executablePath = process.env.CHROMIUM || "/usr/bin/chromium";
const userDataDir = mkdtempSync(join(tmpdir(), "fingerwalk-pad-browser-"));
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath,
  headless: true,
  args: [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
  ],
  viewport: { width: W, height: H },
  hasTouch: true,
  isMobile: true,
});
try {
  const page = context.pages()[0] ?? (await context.newPage());
  page.on("console", (m) => console.error("page:", m.text()));
  const connected = () => page.waitForSelector('body[data-state="connected"]', { timeout: 20000 });
  // Records the identifiers the page's own listeners see.
  const spy = () => page.evaluate(() => {
    window.__ids = window.__ids || [];
    for (const name of ["touchstart", "touchmove", "touchend", "touchcancel"]) {
      document.addEventListener(name, (e) => {
        for (const t of e.changedTouches) window.__ids.push([name, t.identifier]);
      }, { capture: true, passive: true });
    }
  });
  const shown = (sel) => page.isVisible(sel);
  const text = async (sel) => (await page.textContent(sel)).replace(/\s+/g, " ").trim();
  await page.goto(url);
  // The first-time overlay: the gesture, until "Got it".
  const helpFirst = await shown("#help");
  const helpText = await text("#help");
  await page.tap("#help-ok");
  const helpAfterOk = await shown("#help");
  await connected();
  await spy();
  // The recording indicator, twice, 1.5 s apart.
  await sleep(300);
  const recStart = await text("#rec");
  await sleep(1500);
  const recLater = await text("#rec");
  const stripFraction = await page.evaluate(() => STRIP_FRACTION);
  const feetH = H * (1 - stripFraction);
  const px = (p) => ({ x: W / 2 + p.x * feetH, y: feetH / 2 - p.y * feetH });
  const cdp = await context.newCDPSession(page);
  const active = new Map();
  const points = () =>
    [...active.entries()]
      .sort((a, b) => a[0] - b[0])
      .map(([id, p]) => point(id, p));
  // Chromium's DevTools touch emulation: touchStart presses the points
  // it lists that are not down yet, touchMove moves the listed points,
  // touchEnd and touchCancel release the listed points (all, if none).
  const touch = (type, pts) => cdp.send("Input.dispatchTouchEvent", { type, touchPoints: pts });
  const point = (id, p) => ({ x: p.x, y: p.y, id, radiusX: 2, radiusY: 2, force: 1 });

  // 1. The walk.
  await sleep(700); // a clock sample first
  const t0 = performance.now();
  for (const s of steps) {
    const wait = s.t_ms - (performance.now() - t0);
    if (wait > 0) await sleep(wait);
    if (s.phase === "start") {
      for (const t of s.touches) active.set(t.id, px(t));
      await touch("touchStart", points());
    } else if (s.phase === "move") {
      for (const t of s.touches) active.set(t.id, px(t));
      await touch("touchMove", points());
    } else {
      // A finger lifts where it last was (the script's end positions are).
      const lifted = s.touches.map((t) => point(t.id, active.get(t.id) ?? px(t)));
      for (const t of s.touches) active.delete(t.id);
      await touch(s.phase === "end" ? "touchEnd" : "touchCancel", lifted);
    }
  }
  await sleep(300);
  const identifiers = await page.evaluate(() => window.__ids);

  // 2. A finger down, then the page reloaded.
  await touch("touchStart", [point(10, px({ x: -0.1, y: 0.1 }))]);
  await sleep(300);
  await page.reload();
  await connected();
  const helpAfterReload = await shown("#help");
  // The emulated finger is still down for Chromium: lift it (the new
  // page never saw it and sends nothing).
  await touch("touchCancel", []).catch(() => {});
  await sleep(300);

  // 3. A finger down, then a touch cancel.
  await touch("touchStart", [point(11, px({ x: 0.1, y: 0.1 }))]);
  await sleep(300);
  await touch("touchCancel", []); // cancels every point down
  await sleep(500);

  // 4. The token refused, repeatedly: the session ended.
  const search = await page.evaluate(() => location.search);
  await page.evaluate(() => {
    history.replaceState(null, "", location.pathname + "?t=" + "0".repeat(32));
    ws.close();
  });
  await page.waitForSelector('body[data-state="ended"]', { timeout: 20000 });
  const refusedText = await text("#notice");
  await page.evaluate((s) => history.replaceState(null, "", location.pathname + s), search);
  await page.tap("#notice");
  await connected();

  // 5. Stop, with its confirmation.
  await page.tap("#stop");
  const confirmShown = await shown("#confirm");
  await page.tap("#stop-no");
  const confirmAfterNo = await shown("#confirm");
  const stateAfterNo = await page.evaluate(() => document.body.dataset.state);
  await page.tap("#stop");
  await page.tap("#stop-yes");
  await page.waitForSelector('body[data-state="ended"]', { timeout: 20000 });
  const endedText = await text("#notice");
  console.log(JSON.stringify({
    done: true, viewport: [W, H], strip_fraction: stripFraction, identifiers,
    help_first: helpFirst, help_text: helpText, help_after_ok: helpAfterOk, help_after_reload: helpAfterReload,
    rec_start: recStart, rec_later: recLater, refused_text: refusedText,
    confirm_shown: confirmShown, confirm_after_no: confirmAfterNo, state_after_no: stateAfterNo,
    ended_text: endedText,
  }));
} finally {
  await context.close();
  rmSync(userDataDir, { recursive: true, force: true });
}
