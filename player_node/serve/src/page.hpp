// SPDX-License-Identifier: MIT
// The page LiveServer serves at `/`: the stream of every face, each face alone (drawn from the
// same stream, so a page is one connection) and the live latency from /stats.json.
#pragma once

#include <string_view>

namespace player::detail {

// @W@, @H@ and @FACES@ (a JSON array of the tiles) are filled in when the page is served.
inline constexpr std::string_view kPage = R"html(<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>fapcast live player</title>
<style>
body { font: 14px sans-serif; background: #1e1e1e; color: #ddd; margin: 12px; }
h1 { font-size: 18px; margin: 0 0 8px; } h2 { font-size: 15px; margin: 14px 0 4px; }
#latency { font: 15px monospace; margin: 6px 0 10px; }
.face { display: inline-block; margin: 0 10px 10px 0; text-align: center; }
canvas { background: #000; display: block; }
</style></head>
<body>
<h1>fapcast live player</h1>
<div id="latency">source &rarr; served: waiting for the first picture</div>
<img id="grid" src="/stream.mjpg" width="@W@" height="@H@" alt="every face, live">
<h2>Each face alone</h2>
<div id="faces"></div>
<script>
"use strict";
const grid = document.getElementById("grid");
let views = [];
function layout(faces) {
  const box = document.getElementById("faces");
  const key = JSON.stringify(faces.map(f => [f.id, f.x, f.y, f.width, f.height]));
  if (key === box.dataset.key) return;
  box.dataset.key = key;
  box.textContent = "";
  views = faces.map(f => {
    const div = document.createElement("div");
    div.className = "face";
    const canvas = document.createElement("canvas");
    canvas.width = f.width;
    canvas.height = f.height;
    const label = document.createElement("div");
    label.textContent = f.id;
    div.append(canvas, label);
    box.append(div);
    return {f, ctx: canvas.getContext("2d")};
  });
}
function draw() {
  if (grid.complete && grid.naturalWidth > 0) {
    for (const v of views) {
      v.ctx.drawImage(grid, v.f.x, v.f.y, v.f.width, v.f.height, 0, 0, v.f.width, v.f.height);
    }
  }
  requestAnimationFrame(draw);
}
const ms = v => (v === null || v === undefined) ? "-" : v.toFixed(1);
async function poll() {
  try {
    const s = await (await fetch("/stats.json", {cache: "no-store"})).json();
    layout(s.faces);
    const l = s.latency_ms.source_to_served;
    document.getElementById("latency").textContent =
      "source \u2192 served: " + ms(l.last) + " ms now, p50 " + ms(l.median) + ", p99 " +
      ms(l.p99) + " (last 10 s) \u00b7 " + s.viewers.now + "/" + s.viewers.max + " viewers \u00b7 " +
      s.frames + " frames";
  } catch (e) {
    document.getElementById("latency").textContent = "the player is gone";
  }
  setTimeout(poll, 500);
}
layout(@FACES@);
requestAnimationFrame(draw);
poll();
</script>
</body></html>
)html";

}  // namespace player::detail
