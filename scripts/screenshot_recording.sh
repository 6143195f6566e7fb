#!/usr/bin/env bash
# Reproduce docs/images/recording.png: the rerun recording of tasks/holes.yaml in the
# rerun web viewer, captured with headless Chromium.
#
#   scripts/screenshot_recording.sh [OUT.png]        (default docs/images/recording.png)
#
# Steps: plan tasks/holes.yaml into a temporary folder; serve its plan.rrd with the
# rerun wheel's own web viewer (`rerun --serve-web`, loopback only); open it in
# headless Chromium (software WebGL through SwiftShader) driven over the DevTools
# protocol by a small Node script (Node >= 20, no packages); wait until the viewer has
# loaded the recording and stopped redrawing; pause playback, put the time cursor on
# pose POSE (default 6, hole-07, the nominal hole), bring the heat-map tab of the
# planned branch to the front, collapse the blueprint, selection and time panels; take
# a 1600x1000 screenshot and shrink it with pngquant (or Pillow when pngquant is
# missing).
#
# Needs: .venv (rerun-sdk 0.41), chromium (apt-get install -y chromium), node >= 20;
# pngquant is optional. Environment: POSE (pose index), CHROMIUM (browser binary),
# LOAD_TIMEOUT_S (longest wait for the viewer, default 240).
#
# The clicks land at fixed positions of the viewer's 1600x1000 layout for this task's
# blueprint (four plots, eight heat-map tabs); another task or rerun version may need
# other positions. Each panel toggle is checked (the screen must change) and retried.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
OUT=$(realpath -m "${1:-$ROOT/docs/images/recording.png}")
POSE=${POSE:-6}
CHROMIUM=${CHROMIUM:-chromium}
LOAD_TIMEOUT_S=${LOAD_TIMEOUT_S:-240}
PY="$ROOT/.venv/bin/python"

for tool in "$CHROMIUM" node; do
    command -v "$tool" >/dev/null || { echo "error: $tool not found" >&2; exit 2; }
done

WORK=$(mktemp -d /tmp/screenshot_recording.XXXXXX)
PIDS=()
cleanup() {
    # Stop the process groups started below (each was started with setsid), then the files.
    for pid in "${PIDS[@]}"; do
        kill -TERM -- "-$pid" 2>/dev/null || true
    done
    for pid in "${PIDS[@]}"; do
        for _ in $(seq 50); do kill -0 -- "-$pid" 2>/dev/null || break; sleep 0.1; done
        kill -KILL -- "-$pid" 2>/dev/null || true
    done
    rm -rf "$WORK"
}
trap cleanup EXIT

free_port() {
    "$PY" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

echo "planning tasks/holes.yaml into $WORK/run" >&2
"$ROOT/.venv/bin/plan" run "$ROOT/tasks/holes.yaml" --out "$WORK/run" --quiet >"$WORK/plan.log"

# Position (0-based) of the planned branch's tab in the blueprint's tab container.
TAB_INDEX=$("$PY" - "$WORK/run/plan.mcap" "$POSE" <<'EOF'
import sys
from pathlib import Path

from pipeline.record.mcap_archive import read_archive
from pipeline.record.rerun_recording import branches_shown

record = read_archive(Path(sys.argv[1]))
pose = int(sys.argv[2])
if record.heatmap is None or not 0 <= pose < record.pose_count:
    raise SystemExit(f"no heat map, or pose {pose} outside 0..{record.pose_count - 1}")
print(branches_shown(record).index(int(record.heatmap.path_branch[pose])))
EOF
)

WEB_PORT=$(free_port)
GRPC_PORT=$(free_port)
echo "serving the recording: web viewer on 127.0.0.1:$WEB_PORT, gRPC on 127.0.0.1:$GRPC_PORT" >&2
BROWSER=true setsid "$ROOT/.venv/bin/rerun" "$WORK/run/plan.rrd" --serve-web --bind 127.0.0.1 \
    --web-viewer-port "$WEB_PORT" --port "$GRPC_PORT" >"$WORK/rerun.log" 2>&1 &
PIDS+=($!)
for _ in $(seq 100); do
    curl -fs "http://127.0.0.1:$WEB_PORT/" >/dev/null 2>&1 && break
    sleep 0.2
done
curl -fs "http://127.0.0.1:$WEB_PORT/" >/dev/null || { cat "$WORK/rerun.log" >&2; exit 1; }

# Headless Chromium, no network but loopback, software WebGL, a fresh profile.
setsid "$CHROMIUM" --headless --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader \
    --disable-quic --no-first-run --no-default-browser-check --disable-background-networking \
    --disable-component-update --disable-sync --disable-extensions --mute-audio \
    --user-data-dir="$WORK/chromium" --window-size=1600,1000 --remote-debugging-port=0 \
    about:blank >"$WORK/chromium.log" 2>&1 &
PIDS+=($!)
for _ in $(seq 100); do
    [[ -s "$WORK/chromium/DevToolsActivePort" ]] && break
    sleep 0.2
done
DEVTOOLS_PORT=$(head -1 "$WORK/chromium/DevToolsActivePort")

cat >"$WORK/capture.mjs" <<'EOF'
// Drive the rerun web viewer in Chromium over the DevTools protocol and save a PNG.
// argv: devtools port, viewer URL, output PNG, pose, tab index, load timeout (s).
import { writeFileSync } from "node:fs";

const [devtoolsPort, url, out, pose, tabIndex, loadTimeoutS] = process.argv.slice(2);
const sleep = (s) => new Promise((resolve) => setTimeout(resolve, s * 1000));
const t0 = Date.now();
const log = (what) => console.error(`[${((Date.now() - t0) / 1000).toFixed(1)} s] ${what}`);

const targets = await (await fetch(`http://127.0.0.1:${devtoolsPort}/json/list`)).json();
const ws = new WebSocket(targets.find((t) => t.type === "page").webSocketDebuggerUrl);
await new Promise((resolve, reject) => {
  ws.addEventListener("open", resolve);
  ws.addEventListener("error", reject);
});
let nextId = 0;
let appStarted = false;
const pending = new Map();
ws.addEventListener("message", (event) => {
  const msg = JSON.parse(event.data);
  if (msg.id !== undefined && pending.has(msg.id)) {
    pending.get(msg.id)(msg);
    pending.delete(msg.id);
  } else if (msg.method === "Runtime.consoleAPICalled") {
    const text = msg.params.args.map((a) => a.value ?? a.description).join(" ");
    if (text.includes("App started")) appStarted = true;
    if (/^\s*(ERROR|panicked)/.test(text)) console.error("viewer:", text.slice(0, 300));
  }
});
const send = (method, params = {}) =>
  new Promise((resolve, reject) => {
    const id = ++nextId;
    pending.set(id, (msg) => (msg.error ? reject(new Error(`${method}: ${msg.error.message}`)) : resolve(msg.result)));
    ws.send(JSON.stringify({ id, method, params }));
  });

const screenshot = async () => (await send("Page.captureScreenshot", { format: "png" })).data;
const move = (x, y) => send("Input.dispatchMouseEvent", { type: "mouseMoved", x, y });
// The viewer renders slowly in software: let it see the hover before the press.
async function click(x, y, clickCount = 1) {
  await move(x, y);
  await sleep(0.6);
  for (let n = 1; n <= clickCount; n++) {
    await send("Input.dispatchMouseEvent", { type: "mousePressed", x, y, button: "left", clickCount: n });
    await sleep(0.1);
    await send("Input.dispatchMouseEvent", { type: "mouseReleased", x, y, button: "left", clickCount: n });
    await sleep(0.1);
  }
}
async function key(keyName, code, vk, modifiers = 0, text = undefined) {
  await send("Input.dispatchKeyEvent", { type: "keyDown", key: keyName, code, windowsVirtualKeyCode: vk, modifiers, text });
  await sleep(0.2);
  await send("Input.dispatchKeyEvent", { type: "keyUp", key: keyName, code, windowsVirtualKeyCode: vk, modifiers });
  await sleep(0.2);
}
// Wait until two screenshots `interval` s apart are identical (the viewer idles).
async function settle(minS, maxS, interval = 3) {
  const start = Date.now();
  let previous = null;
  for (;;) {
    await sleep(interval);
    const shot = await screenshot();
    const elapsed = (Date.now() - start) / 1000;
    if (shot === previous && elapsed >= minS && appStarted) return shot;
    if (elapsed > maxS) throw new Error(`viewer still changing (or not started) after ${maxS} s`);
    previous = shot;
  }
}
const PARK = [1100, 17]; // an empty spot of the top bar, away from every widget
// Click a panel toggle until the settled screen differs from `before` (the slow
// viewer sometimes drops a click); returns the new settled screen.
async function toggle(x, y, name, before) {
  for (let attempt = 0; attempt < 4; attempt++) {
    await click(x, y);
    await move(...PARK);
    const after = await settle(0, 120, 1.5);
    if (after !== before) {
      log(`${name} toggled`);
      return after;
    }
  }
  throw new Error(`the ${name} toggle did not respond`);
}

await send("Runtime.enable");
await send("Page.enable");
await send("Emulation.setDeviceMetricsOverride", { width: 1600, height: 1000, deviceScaleFactor: 1, mobile: false });
await send("Emulation.setEmulatedMedia", { features: [{ name: "prefers-color-scheme", value: "light" }] });
await send("Page.navigate", { url });
await settle(15, Number(loadTimeoutS));
log("recording loaded");

await key(" ", "Space", 32); // pause: the viewer follows the newest data on load
await sleep(1);
await click(132, 452 + 24 * Number(tabIndex), 2); // the branch's view in the blueprint tree: its tab comes to the front
await sleep(1);
await click(400, 864); // the time cursor's text field in the time panel
await key("a", "KeyA", 65, 2); // Ctrl+A
for (const c of String(pose)) await key(c, `Digit${c}`, 48 + Number(c), 0, c);
await key("Enter", "Enter", 13);
await click(...PARK); // leave the text field
let screen = await settle(0, 120, 1.5);
log(`time cursor on pose ${pose}, heat-map tab ${tabIndex} in front`);
screen = await toggle(1520, 17, "blueprint panel", screen);
screen = await toggle(1548, 17, "time panel", screen);
screen = await toggle(1576, 17, "selection panel", screen);
writeFileSync(out, Buffer.from(screen, "base64"));
log("captured");
ws.close();
EOF

VIEWER_URL="http://127.0.0.1:$WEB_PORT/?persist=false&url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A$GRPC_PORT%2Fproxy"
echo "capturing pose $POSE (heat-map tab $TAB_INDEX) from $VIEWER_URL" >&2
node --experimental-websocket --no-warnings "$WORK/capture.mjs" "$DEVTOOLS_PORT" "$VIEWER_URL" \
    "$WORK/raw.png" "$POSE" "$TAB_INDEX" "$LOAD_TIMEOUT_S"

mkdir -p "$(dirname "$OUT")"
if command -v pngquant >/dev/null; then
    pngquant --speed 1 --strip --force --output "$OUT" "$WORK/raw.png"
else
    "$PY" - "$WORK/raw.png" "$OUT" <<'EOF'
import sys

from PIL import Image

Image.open(sys.argv[1]).convert("RGB").quantize(256, method=Image.Quantize.MEDIANCUT).save(sys.argv[2], optimize=True)
EOF
fi
echo "wrote $OUT ($(stat -c %s "$OUT") bytes)" >&2
