// snhc-gl studio: plain JavaScript, no build step, nothing fetched from elsewhere.
"use strict";
const $ = (id) => document.getElementById(id);

async function json(response) {
  const body = await response.json().catch(() => ({ error: response.statusText }));
  if (!response.ok) throw new Error(body.error || response.statusText);
  return body;
}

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
    if (!answer.ok) throw new Error((await answer.json()).error || "no sample");
    player.src = URL.createObjectURL(await answer.blob());
    player.hidden = false;
    await player.play().catch(() => {});  // (a browser may refuse to play unasked)
  } catch (error) {
    $("voice-error").textContent = error.message;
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
  fill($("head"), options.head, "calm");
  fill($("gaze"), options.gaze, "natural");
  fill($("character"), [["", "none: the photo's face"],
                        ...options.characters.map((c) => [c, c])], "");
  more(options.fields);
  for (const clip of await json(await fetch("/api/clips"))) follow(show(clip));
}

function show(clip) {
  let item = document.querySelector(`[data-clip="${clip.id}"]`);
  if (!item) {
    item = $("clip-item").content.firstElementChild.cloneNode(true);
    item.dataset.clip = clip.id;
    $("clips").prepend(item);
  }
  item.querySelector(".said").textContent = clip.text || "(a recording)";
  const bar = item.querySelector("progress");
  bar.max = Math.max(clip.total, 1);
  bar.value = clip.state === "done" ? bar.max : clip.done;
  item.querySelector(".state").textContent =
    clip.state === "rendering" ? `frame ${clip.done} of ${clip.total}` : clip.state;
  item.querySelector(".error").textContent = clip.error;
  item.dataset.state = clip.state;
  if (clip.state === "done" && !item.dataset.shown) {
    item.dataset.shown = "1";
    const video = item.querySelector("video");
    const mp4 = Object.keys(clip.files).find((n) => n.endsWith(".mp4"));
    video.src = clip.files[mp4];
    const vtt = Object.keys(clip.files).find((n) => n.endsWith(".vtt"));
    if (vtt) {
      const track = document.createElement("track");
      Object.assign(track, { kind: "subtitles", srclang: "en", label: "words",
                             src: clip.files[vtt], default: true });
      video.append(track);
    }
    video.hidden = false;
    const links = item.querySelector(".downloads");
    for (const [name, url] of Object.entries(clip.files)) {
      if (name === "job.json") continue;
      const a = document.createElement("a");
      const saved = (clip.names || {})[name] || name;
      Object.assign(a, { href: url, download: saved, textContent: saved });
      links.append(a);
    }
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
  // the file's names join the list (the server checks the file itself)
  const file = $("expressions").files[0];
  if (!file) return;
  try {
    const names = Object.keys(JSON.parse(await file.text()).expressions || {});
    const known = new Set([...$("expression").options].map((o) => o.value));
    fill($("expression"), names.filter((n) => !known.has(n)));
  } catch (error) {
    $("clip-error").textContent = `${file.name} is not JSON: ${error.message}`;
  }
});

$("clip").addEventListener("submit", async (event) => {
  event.preventDefault();
  $("clip-error").textContent = "";
  const form = new FormData($("clip"));
  if (!$("audio").files.length) form.delete("audio");
  if (!$("expressions").files.length) form.delete("expressions");
  try {
    const made = await json(await fetch("/api/clips", { method: "POST", body: form }));
    follow(show({ id: made.clip, text: form.get("text"), state: "queued", done: 0,
                  total: 0, error: "", files: {} }));
  } catch (error) {
    $("clip-error").textContent = error.message;
  }
});

$("face-form").addEventListener("submit", async (event) => {
  event.preventDefault();
  $("face-error").textContent = "";
  $("fit").disabled = true;
  try {
    const fitted = await json(await fetch("/api/faces",
      { method: "POST", body: new FormData($("face-form")) }));
    $("face").value = fitted.face;
    $("fit-quality").textContent = fitted.quality;
    $("warnings").replaceChildren(...fitted.warnings.map((w) => {
      const li = document.createElement("li"); li.textContent = w; return li;
    }));
    $("mesh").src = fitted.mesh;
    $("mesh").hidden = false;
    $("face-note").textContent = "The next clips use this face.";
    $("show-sheets").hidden = false;
    $("sheets").replaceChildren();
  } catch (error) {
    $("face-error").textContent = error.message;
  } finally {
    $("fit").disabled = false;
  }
});

$("show-sheets").addEventListener("click", async () => {
  $("show-sheets").disabled = true;
  try {
    const urls = await json(await fetch(`/api/faces/${$("face").value}/sheets`));
    $("sheets").replaceChildren(...urls.map((url) => {
      const img = document.createElement("img");
      Object.assign(img, { src: url, alt: url.split("/").pop() });
      return img;
    }));
  } catch (error) {
    $("face-error").textContent = error.message;
  } finally {
    $("show-sheets").disabled = false;
  }
});

start().catch((error) => { $("clip-error").textContent = error.message; });
