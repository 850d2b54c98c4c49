// snhc-gl studio: plain JavaScript, no build step, nothing fetched from elsewhere.
"use strict";
const $ = (id) => document.getElementById(id);

async function json(response) {
  const body = await response.json().catch(() => ({ error: response.statusText }));
  if (!response.ok) {
    const error = new Error(body.error || response.statusText);
    Object.assign(error, { detail: body.detail || "", points: body.points || null });
    throw error;
  }
  return body;
}

// A message in the page's words, with the engine's own line in a "Details" fold.
function say(box, error) {
  box.replaceChildren();
  if (!error) return;
  const line = document.createElement("p");
  line.textContent = capital(error.message || String(error));
  box.append(line);
  if (error.detail) {
    const fold = document.createElement("details");
    const summary = document.createElement("summary");
    summary.textContent = "Details";
    const more = document.createElement("p");
    more.textContent = error.detail;
    fold.append(summary, more);
    box.append(fold);
  }
}

const capital = (text) => text.charAt(0).toUpperCase() + text.slice(1);

function fill(select, items, chosen) {
  for (const item of items) {
    const [value, label] = Array.isArray(item) ? item : [item, item];
    const option = new Option(label, value, false, value === chosen);
    select.add(option);
  }
}

// The voice menu: the server's groups (natural first; characters and effects last, shown
// when "more voices" is ticked) as option groups; "Hear it" plays the chosen voice's sample.
function voices(entries) {
  const select = $("voice");
  const groups = new Map();
  for (const e of entries) {
    if (!groups.has(e.group)) {
      const group = document.createElement("optgroup");
      group.label = e.group;
      select.append(group);
      groups.set(e.group, group);
    }
    groups.get(e.group).append(new Option(e.label, e.name, false, e.name === ""));
  }
  const more = [...groups.values()].filter((g) => g.label.startsWith("More"));
  const shown = () => { for (const g of more) g.hidden = !$("more-voices").checked; };
  $("more-voices").addEventListener("change", shown);
  shown();
}

$("intensity").addEventListener("input", () => {
  $("intensity-shown").value = $("intensity").value;
});

$("hear").addEventListener("click", async () => {
  const player = $("voice-sample");
  $("hear").disabled = true;
  $("voice-error").textContent = "";
  try {
    const answer = await fetch("/api/voices/sample?name=" + encodeURIComponent($("voice").value));
    if (!answer.ok) await json(answer);  // throws the server's message
    player.src = URL.createObjectURL(await answer.blob());
    player.hidden = false;
    await player.play().catch(() => {});  // (a browser may refuse to play unasked)
  } catch (error) {
    $("voice-error").textContent = capital(error.message);
  } finally {
    $("hear").disabled = false;
  }
});

// The form's other options, from the server's one table (options.STUDIO): each one the
// page does not lay out itself becomes a field of "More options", as the table says it.
function more(fields) {
  const box = $("more");
  for (const f of fields) {
    if ($("clip").elements.namedItem(f.name)) continue;  // the form lays this one out
    const label = document.createElement("label");
    label.title = f.help;
    let input;
    if (f.kind === "choice") {
      input = document.createElement("select");
      fill(input, f.choices, String(f.default));
    } else {
      input = document.createElement("input");
      if (f.kind === "flag") {
        input.type = "checkbox";
        input.value = "true";  // what a job line says for yes
      } else {
        input.type = f.kind === "number" ? "number" : "text";
        for (const key of ["min", "max", "step"]) if (f[key] !== undefined) input[key] = f[key];
        if (f.default !== null) input.value = String(f.default);
      }
    }
    input.id = input.name = f.name;
    label.append(f.label + " ", input);
    box.append(label);
  }
  box.hidden = !box.querySelector("label");
}

async function start() {
  const options = await json(await fetch("/api/options"));
  fill($("lang"), options.languages, "en-us");
  voices(options.voices);
  fill($("expression"), options.expressions, "neutral");
  fill($("tag-expression"), options.expressions.filter((n) => n !== "neutral"), "joy");
  fill($("head"), options.head, "calm");
  fill($("gaze"), options.gaze, "natural");
  more(options.fields);
  await gallery();
  count();
  for (const clip of await json(await fetch("/api/clips"))) follow(show(clip));
}

// ---- who speaks: the bundled face, the drawn characters, this visit's photos -------------
async function gallery(chosen) {
  const faces = await json(await fetch("/api/gallery"));
  const box = $("gallery");
  box.replaceChildren();
  for (const f of faces) {
    const label = document.createElement("label");
    label.className = "face-choice";
    const input = Object.assign(document.createElement("input"),
      { type: "radio", name: "who", value: f.id });
    const img = Object.assign(document.createElement("img"), { src: f.thumb, alt: "" });
    const name = document.createElement("span");
    name.textContent = f.label;
    label.append(input, img, name);
    box.append(label);
    input.addEventListener("change", () => choose(f));
    if (f.id === (chosen || "bundled")) { input.checked = true; choose(f); }
  }
}

function choose(f) {
  $("face").value = f.kind === "photo" ? f.id : "";
  $("character").value = f.kind === "character" ? f.id : "";
  $("chosen-thumb").src = f.thumb;
  $("chosen-label").textContent = f.label;
}

// ---- the script: pauses, emphasis and expressions written in for the user ---------------
function ssml(text) {
  // the text as SSML (a pause and emphasis are SSML's): wrapped, its own < & > escaped
  if (/^\s*<speak[\s>]/.test(text)) return text;
  return "<speak>" + text.replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;") +
         "</speak>";
}

function insert(before, after = "") {
  const box = $("text");
  let { selectionStart: start, selectionEnd: end, value } = box;
  const wrapped = ssml(value);
  if (wrapped !== value) {  // the cursor moves past "<speak>" and any escapes before it
    const shift = (i) => ssml(value.slice(0, i)).length - "</speak>".length;
    [start, end, value] = [shift(start), shift(end), wrapped];
  }
  const open = value.indexOf(">") + 1;
  const close = value.includes("</speak>") ? value.lastIndexOf("</speak>") : value.length;
  const inner = Math.min(Math.max(start, open), close);  // inside <speak ...>...</speak>
  const last = Math.min(Math.max(end, inner), close);
  box.value = value.slice(0, inner) + before + value.slice(inner, last) + after + value.slice(last);
  box.focus();
  box.selectionStart = box.selectionEnd = last + before.length + after.length;
  count();
}

$("add-pause").addEventListener("click", () => insert(' <break time="500ms"/> '));
$("add-emphasis").addEventListener("click", () => insert("<emphasis>", "</emphasis>"));
$("add-expression").addEventListener("click", () => {
  const box = $("text");
  const at = box.selectionStart;
  box.value = box.value.slice(0, at) + `[${$("tag-expression").value}] ` + box.value.slice(at);
  box.focus();
  count();
});

// Words and the clip's expected length, at the form's rate, with its pauses.
function count() {
  const text = $("text").value;
  const spoken = text.replace(/<[^>]*>|\[[^\]]*\]|&\w+;/g, " ");
  const words = (spoken.match(/[\p{L}\p{N}]+(?:['’-][\p{L}\p{N}]+)*/gu) || []).length;
  let pauses = 0;
  for (const m of text.matchAll(/time\s*=\s*["']([\d.]+)\s*(ms|s)/g)) {
    pauses += parseFloat(m[1]) / (m[2] === "ms" ? 1000 : 1);
  }
  const rate = Number($("rate").value) || 175;
  const seconds = Math.round(words * 60 / rate + pauses + 0.5);
  $("script-count").textContent = words ?
    `${words} word${words === 1 ? "" : "s"}, about ${seconds} second${seconds === 1 ? "" : "s"}` :
    "no words yet";
}
$("text").addEventListener("input", count);
$("rate").addEventListener("input", count);

// ---- clips ----------------------------------------------------------------------------
function show(clip) {
  let item = document.querySelector(`[data-clip="${clip.id}"]`);
  if (!item) {
    item = $("clip-item").content.firstElementChild.cloneNode(true);
    item.dataset.clip = clip.id;
    $("clips").prepend(item);
  }
  item.querySelector(".said").textContent = clip.text || "(a recording)";
  item.querySelector(".who").textContent =
    [clip.face, clip.voice || "the default voice"].filter(Boolean).join(" · ");
  const bar = item.querySelector("progress");
  bar.max = Math.max(clip.total, 1);
  bar.value = clip.state === "done" ? bar.max : clip.done;
  item.querySelector(".state").textContent =
    clip.state === "rendering" ? `frame ${clip.done} of ${clip.total}` : clip.state;
  say(item.querySelector(".error"), clip.error ? { message: clip.error } : null);
  item.dataset.state = clip.state;
  if (clip.state === "done" || clip.state === "failed") {
    const again = item.querySelector(".again");
    again.hidden = false;
    again.onclick = () => {  // its text, face and voice back in the form
      $("text").value = clip.text;
      const face = [...document.querySelectorAll("#gallery input")].find((i) => i.value === clip.who);
      if (face) { face.checked = true; face.dispatchEvent(new Event("change")); }
      if ([...$("voice").options].some((o) => o.value === (clip.voice || ""))) {
        $("voice").value = clip.voice || "";
      }
      count();
      $("text").focus();
      $("text").scrollIntoView({ block: "center" });
    };
  }
  if (clip.state === "done" && !item.dataset.shown) {
    item.dataset.shown = "1";
    bar.hidden = true;
    const video = item.querySelector("video");
    const mp4 = Object.keys(clip.files).find((n) => /\.(mp4|webm)$/.test(n));  // the video
    const names = clip.names || {};
    video.src = clip.files[mp4];
    const vtt = Object.keys(clip.files).find((n) => n.endsWith(".vtt"));
    if (vtt) {
      const track = document.createElement("track");
      Object.assign(track, { kind: "subtitles", srclang: "en", label: "words",
                             src: clip.files[vtt], default: !clip.burned });  // not twice
      video.append(track);
    }
    video.hidden = false;
    Object.assign(item.querySelector(".download"),
                  { href: clip.files[mp4], download: names[mp4] || mp4, hidden: false,
                    title: (clip.about || {})[mp4] || "" });
    const links = item.querySelector(".downloads");
    for (const [name, url] of Object.entries(clip.files)) {
      if (name === "job.json" || name === mp4) continue;
      const li = document.createElement("li");
      const a = document.createElement("a");
      const saved = names[name] || name;
      Object.assign(a, { href: url, download: saved, textContent: saved });
      li.append(a, document.createTextNode(": " + ((clip.about || {})[name] || "")));
      links.append(li);
    }
    item.querySelector(".developers").hidden = !links.children.length;
  }
  return clip;
}

function follow(clip) {
  if (clip.state === "done" || clip.state === "failed") return;
  const events = new EventSource(`/api/clips/${clip.id}/events`);
  events.onmessage = (message) => {
    const now = show(JSON.parse(message.data));
    if (now.state === "done" || now.state === "failed") events.close();
  };
}

$("expressions").addEventListener("change", async () => {
  // the file's names join the lists (the server checks the file itself)
  const file = $("expressions").files[0];
  if (!file) return;
  try {
    const names = Object.keys(JSON.parse(await file.text()).expressions || {});
    for (const select of [$("expression"), $("tag-expression")]) {
      const known = new Set([...select.options].map((o) => o.value));
      fill(select, names.filter((n) => !known.has(n)));
    }
  } catch (error) {
    say($("clip-error"), { message: `${file.name} is not an expressions file (JSON)`,
                           detail: error.message });
  }
});

$("clip").addEventListener("submit", async (event) => {
  event.preventDefault();
  say($("clip-error"), null);
  const form = new FormData($("clip"));
  for (const key of ["audio", "expressions", "background"]) {
    if (!$(key).files.length) form.delete(key);
  }
  form.delete("who");
  try {
    const made = await json(await fetch("/api/clips", { method: "POST", body: form }));
    follow(show({ id: made.clip, text: form.get("text"), state: "queued", done: 0,
                  total: 0, error: "", files: {}, face: $("chosen-label").textContent,
                  who: form.get("character") || form.get("face") || "bundled",
                  voice: form.get("voice") || "" }));
  } catch (error) {
    say($("clip-error"), error);
  }
});

// ---- a photo: fitted, or placed by clicking where no face is found ------------------------
async function fit(points) {
  say($("face-error"), null);
  $("fit").disabled = $("points-fit").disabled = true;
  $("fit-progress").hidden = false;
  const form = new FormData($("face-form"));
  if (points) form.set("points", JSON.stringify(points));
  try {
    const fitted = await json(await fetch("/api/faces", { method: "POST", body: form }));
    $("points-panel").hidden = true;
    $("fit-quality").textContent = fitted.sentence;
    $("fit-detail").textContent = fitted.quality;
    $("warnings").replaceChildren(...fitted.warnings.map((w) => {
      const li = document.createElement("li"); li.textContent = capital(w); return li;
    }));
    $("mesh").src = fitted.mesh;
    $("fit-result").hidden = false;
    $("sheets").replaceChildren();
    $("show-sheets").dataset.face = fitted.face;
    await gallery(fitted.face);  // the new photo joins the gallery, chosen
  } catch (error) {
    say($("face-error"), error);
    if (error.points && !points) place(error.points);
  } finally {
    $("fit").disabled = false;
    $("fit-progress").hidden = true;
    $("points-fit").disabled = !(clicks.wanted.length && clicks.got.length === clicks.wanted.length);
  }
}

const clicks = { wanted: [], got: [] };

function place(wanted) {
  // the photo shown to be clicked: each place in turn, a dot at each click
  Object.assign(clicks, { wanted, got: [] });
  $("points-img").src = URL.createObjectURL($("photo").files[0]);
  $("points-panel").hidden = false;
  $("fit-result").hidden = true;
  marks();
}

function marks() {
  const box = $("points-photo");
  box.querySelectorAll(".dot").forEach((d) => d.remove());
  const img = $("points-img");
  for (const [x, y] of clicks.got) {
    const dot = document.createElement("span");
    dot.className = "dot";
    dot.style.left = `${100 * x / img.naturalWidth}%`;
    dot.style.top = `${100 * y / img.naturalHeight}%`;
    box.append(dot);
  }
  const n = clicks.got.length, all = clicks.wanted.length;
  $("points-step").textContent = n < all ?
    `Or show where the face is: click ${clicks.wanted[n][1]} (${n + 1} of ${all}).` :
    "All six placed. Fit with these points, or undo one to move it.";
  $("points-fit").disabled = n < all;
}

function addPoint(x, y) {  // photo pixels; none past the places asked for (false)
  if (clicks.got.length >= clicks.wanted.length) return false;
  clicks.got.push([x, y]);
  marks();
  return true;
}

$("points-img").addEventListener("click", (event) => {
  const img = $("points-img"), box = img.getBoundingClientRect();
  addPoint((event.clientX - box.left) * img.naturalWidth / box.width,
           (event.clientY - box.top) * img.naturalHeight / box.height);
});
// The keyboard's way: a cross moved with the arrow keys, a point placed with Enter.
const cross = { x: 0.5, y: 0.5 };  // as fractions of the photo
function showCross() {
  Object.assign($("points-cursor").style, { left: `${100 * cross.x}%`, top: `${100 * cross.y}%` });
  $("points-cursor").hidden = false;
}
$("points-img").addEventListener("keydown", (event) => {
  const step = event.shiftKey ? 0.05 : 0.01;
  const moves = { ArrowLeft: [-step, 0], ArrowRight: [step, 0], ArrowUp: [0, -step],
                  ArrowDown: [0, step] };
  if (moves[event.key]) {
    cross.x = Math.min(1, Math.max(0, cross.x + moves[event.key][0]));
    cross.y = Math.min(1, Math.max(0, cross.y + moves[event.key][1]));
    showCross();
  } else if (event.key === "Enter" || event.key === " ") {
    const img = $("points-img");
    if (!addPoint(cross.x * img.naturalWidth, cross.y * img.naturalHeight)) return;
  } else {
    return;
  }
  event.preventDefault();
});
$("points-img").addEventListener("focus", showCross);
$("points-img").addEventListener("load", marks);
$("points-undo").addEventListener("click", () => { clicks.got.pop(); marks(); });
$("points-fit").addEventListener("click", () => fit(Object.fromEntries(
  clicks.wanted.map(([name], i) => [name, clicks.got[i]]))));

$("face-form").addEventListener("submit", (event) => {
  event.preventDefault();
  $("points-panel").hidden = true;
  fit(null);
});

$("show-sheets").addEventListener("click", async () => {
  $("show-sheets").disabled = true;
  try {
    const urls = await json(await fetch(`/api/faces/${$("show-sheets").dataset.face}/sheets`));
    $("sheets").replaceChildren(...urls.map((url) => {
      const img = document.createElement("img");
      Object.assign(img, { src: url, alt: url.split("/").pop().replace(/\.png$/, "") });
      return img;
    }));
  } catch (error) {
    say($("face-error"), error);
  } finally {
    $("show-sheets").disabled = false;
  }
});

start().catch((error) => say($("clip-error"), error));
