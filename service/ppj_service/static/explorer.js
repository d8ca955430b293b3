// The explorer page: fetches /v1/samples as little-endian binary rows and draws them on a canvas, a prefix at a
// time. Its settings live in the page's query string (/?count=256&seed=7&show=16), so a view can be linked.
"use strict";

(() => {
  const $ = (id) => document.getElementById(id);
  // More points than this would make the page slow, not the server: the API itself serves up to its max_count.
  const PAGE_MAX = 1 << 20;
  const BYTES = { float32: 4, float64: 8, uint32: 4 };
  const NUMPY = { float32: "<f4", float64: "<f8", uint32: "<u4" };
  const DEFAULTS = {
    count: "256", seed: "0", offset: "0", dtype: "float32", algorithm: "pj-1", dimensions: "1", pair: "0",
    view: "pair", show: "", grid: "square", a: "",
  };
  const COLORS = { paper: "#ffffff", grid: "#c8c8c8", ink: "#1d1d1f", fresh: "#c4410b" };
  const LITTLE_ENDIAN = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;

  // What the server says it serves (/v1/info); without those fields, pj-1 pairs only.
  const server = { algorithms: ["pj-1"], takesAlgorithm: false, maxDimensions: 0, maxCount: PAGE_MAX };
  const state = { ...DEFAULTS };
  let drawn = null; // { key, xs, ys, count }: the last samples fetched
  // The views of a chosen pair p: its own (x, y), or one of its coordinates (horizontal) against one of the other
  // pair q = p xor 1 of its domain (vertical): with sobol-1 the four coordinates of a domain are one 4D point.
  const VIEWS = { xx: ["x", "x"], yy: ["y", "y"], xy: ["x", "y"], yx: ["y", "x"] };
  let loads = 0; // a newer load makes an older one's answer stale

  const digits = (text) => /^[0-9]+$/.test(text);
  const log4 = (n) => Math.floor(Math.log2(n) / 2 + 1e-9);
  const plural = (n, word) => `${n} ${word}${n === 1 ? "" : "s"}`;

  function readUrl() {
    const params = new URLSearchParams(location.search || location.hash.slice(1));
    for (const key of Object.keys(DEFAULTS)) {
      const value = params.get(key);
      if (value !== null && value.trim() !== "") state[key] = value.trim();
    }
  }

  async function readInfo() {
    try {
      const response = await fetch("/v1/info", { headers: { Accept: "application/json" }, cache: "no-store" });
      if (!response.ok) return;
      const info = await response.json();
      if (Array.isArray(info.algorithms) && info.algorithms.length) {
        server.algorithms = info.algorithms.map((a) => (typeof a === "string" ? a : a && a.name)).filter(Boolean);
        server.takesAlgorithm = true;
      } else if (typeof info.algorithm === "string") {
        server.algorithms = [info.algorithm];
      }
      const limits = info.limits || {};
      const dims = limits.max_dimensions || info.max_dimensions || (info.dimensions && info.dimensions.max);
      server.maxDimensions = Number.isInteger(dims) && dims > 1 ? dims : 0;
      if (Number.isInteger(limits.max_count)) server.maxCount = limits.max_count;
    } catch (error) {
      // The page still works with the defaults; the samples request reports what is wrong.
    }
  }

  function setOptions(select, values, chosen) {
    select.replaceChildren(...values.map((v) => new Option(v, v, false, v === chosen)));
  }

  function writeControls() {
    for (const id of ["count", "seed", "offset", "dtype", "dimensions"]) $(id).value = state[id];
    const algorithms = server.algorithms.includes(state.algorithm)
      ? server.algorithms : [...server.algorithms, state.algorithm];
    setOptions($("algorithm"), algorithms, state.algorithm);
    $("algorithm").disabled = algorithms.length < 2;
    $("algorithm-field").hidden = false;
    $("dimensions-field").hidden = !server.maxDimensions;
    $("dimensions").max = String(server.maxDimensions || 1);
    const pairs = digits(state.dimensions) ? Math.min(Number(state.dimensions), 64) : 1;
    setOptions($("pair"), Array.from({ length: pairs }, (_, i) => String(i)), state.pair);
    $("pair-field").hidden = pairs < 2;
    const p = Number(state.pair) || 0;
    const q = p ^ 1;
    const views = q < pairs ? Object.entries(VIEWS) : [];
    $("view").replaceChildren(new Option("x, y of the pair", "pair", false, state.view === "pair"),
      ...views.map(([v, [h, w]]) => new Option(`${h}${p} against ${w}${q}`, v, false, v === state.view)));
    $("view").value = views.some(([v]) => v === state.view) ? state.view : "pair";
    $("view-field").hidden = !views.length;
    $("grid").value = state.grid;
  }

  function readControls() {
    const count = $("count").value.trim();
    if (count !== state.count) state.show = "";
    state.count = count;
    for (const id of ["seed", "offset", "dtype", "algorithm", "dimensions", "pair", "view"]) {
      state[id] = $(id).value.trim();
    }
    if (Number(state.pair) >= Number(state.dimensions)) state.pair = "0";
    if (!(state.view in VIEWS) || (Number(state.pair) ^ 1) >= Number(state.dimensions)) state.view = "pair";
  }

  // The /v1/samples query for the current settings; parameters at their defaults are left out.
  function apiQuery() {
    const q = [["count", state.count], ["seed", state.seed]];
    if (state.offset !== "0") q.push(["offset", state.offset]);
    if (state.dtype !== "float32") q.push(["dtype", state.dtype]);
    if (state.algorithm !== DEFAULTS.algorithm) q.push(["algorithm", state.algorithm]);
    if (state.dimensions !== "1") q.push(["dimensions", state.dimensions]);
    return q.map(([k, v]) => `${k}=${encodeURIComponent(v)}`).join("&");
  }

  // A problem with the settings the server would refuse or that this page cannot draw; null when none.
  function refusal() {
    if (!digits(state.count) || Number(state.count) < 1 || Number(state.count) > Math.min(PAGE_MAX, server.maxCount)) {
      return `count must be an integer in 1..${Math.min(PAGE_MAX, server.maxCount)} on this page ` +
        `(the API serves up to ${server.maxCount}), got '${state.count}'`;
    }
    if (state.algorithm !== DEFAULTS.algorithm && !server.takesAlgorithm) {
      return `this server serves ${server.algorithms.join(", ")} only, not '${state.algorithm}'`;
    }
    if (state.dimensions !== "1" && !server.maxDimensions) return "this server serves one pair per sample only";
    if (!(state.dtype in BYTES)) return `dtype must be one of float32, float64, uint32, got '${state.dtype}'`;
    return null;
  }

  // The body's numbers as doubles in [0, 1): little-endian float32, float64 or uint32 (u * 2^-32).
  function decode(buffer, dtype) {
    const n = buffer.byteLength / BYTES[dtype];
    const out = new Float64Array(n);
    const scale = dtype === "uint32" ? 2 ** -32 : 1;
    if (LITTLE_ENDIAN) {
      const Typed = { float32: Float32Array, float64: Float64Array, uint32: Uint32Array }[dtype];
      const a = new Typed(buffer);
      for (let i = 0; i < n; i++) out[i] = a[i] * scale;
    } else {
      const view = new DataView(buffer);
      const get = { float32: view.getFloat32, float64: view.getFloat64, uint32: view.getUint32 }[dtype];
      for (let i = 0; i < n; i++) out[i] = get.call(view, i * BYTES[dtype], true) * scale;
    }
    return out;
  }

  function setStatus(text, kind) {
    $("status").textContent = text;
    document.body.dataset.state = kind;
  }

  // A request refused or failed: no picture, the reason, and the copy texts of the request (to try it elsewhere).
  function fail(reason) {
    drawn = null;
    const canvas = $("plot");
    canvas.getContext("2d").clearRect(0, 0, canvas.width, canvas.height);
    for (const id of ["level-text", "cells-text"]) $(id).textContent = "";
    $("levels").replaceChildren();
    setStatus(`error: ${reason}`, "error");
    copyTexts();
    markRect();
  }

  async function load() {
    const problem = refusal();
    if (problem) {
      fail(problem);
      return;
    }
    const query = apiQuery();
    const dimensions = Number(state.dimensions);
    if (drawn && drawn.key === query) {
      choosePair();
      render();
      return;
    }
    const token = ++loads;
    setStatus(`fetching ${state.count} samples`, "loading");
    let buffer;
    try {
      const response = await fetch(`/v1/samples?${query}&format=bin`, { headers: { Accept: "application/octet-stream" } });
      if (!response.ok) {
        let detail = `${response.status} ${response.statusText}`;
        try {
          detail = (await response.json()).detail || detail;
        } catch (error) {
          // not problem+json: the status line says enough
        }
        if (token === loads) fail(detail);
        return;
      }
      buffer = await response.arrayBuffer();
    } catch (error) {
      if (token === loads) fail(`the server did not answer (${error.message})`);
      return;
    }
    if (token !== loads) return;
    const count = Number(state.count);
    const expected = count * dimensions * 2 * BYTES[state.dtype];
    if (buffer.byteLength !== expected) {
      fail(`expected ${expected} bytes, got ${buffer.byteLength}`);
      return;
    }
    drawn = { key: query, values: decode(buffer, state.dtype), count, dimensions, bytes: buffer.byteLength };
    choosePair();
    render();
  }

  // The view's two coordinates of every sample, from the rows (count, dimensions, 2) in C order: the chosen pair's
  // (x, y), or a coordinate of it against one of the other pair of its domain (VIEWS).
  function choosePair() {
    const pair = Math.min(Number(state.pair) || 0, drawn.dimensions - 1);
    const view = state.view in VIEWS && (pair ^ 1) < drawn.dimensions ? state.view : "pair";
    if (drawn.pair === pair && drawn.view === view) return;
    const [h, v] = VIEWS[view] || ["x", "y"];
    const other = view === "pair" ? pair : pair ^ 1;
    const xs = new Float64Array(drawn.count);
    const ys = new Float64Array(drawn.count);
    for (let i = 0; i < drawn.count; i++) {
      xs[i] = drawn.values[(i * drawn.dimensions + pair) * 2 + (h === "y" ? 1 : 0)];
      ys[i] = drawn.values[(i * drawn.dimensions + other) * 2 + (v === "y" ? 1 : 0)];
    }
    Object.assign(drawn, { pair, view, xs, ys });
  }

  // How many samples are shown (the prefix), and the grid that goes with it.
  function prefix() {
    const count = drawn.count;
    let show = digits(state.show) ? Number(state.show) : count;
    show = Math.max(1, Math.min(show, count));
    const k = log4(show);
    const m = Math.floor(Math.log2(show) + 1e-9);
    let cols = 0;
    let rows = 0;
    let a = 0;
    if (state.grid === "square") {
      cols = rows = 2 ** k;
    } else if (state.grid === "elementary") {
      a = digits(state.a) ? Math.min(Number(state.a), m) : Math.floor(m / 2);
      cols = 2 ** a;
      rows = 2 ** (m - a);
    }
    // The samples the last level added: the points past 4^k, or the last three quarters of a full level.
    const full = 4 ** k === show;
    const fresh = full ? (show > 1 ? show / 4 : 0) : 4 ** k;
    return { count, show, k, m, a, cols, rows, fresh, full };
  }

  function draw(p) {
    const canvas = $("plot");
    const ratio = window.devicePixelRatio || 1;
    const size = Math.round(canvas.clientWidth * ratio);
    if (canvas.width !== size) canvas.width = canvas.height = size;
    const ctx = canvas.getContext("2d");
    ctx.fillStyle = COLORS.paper;
    ctx.fillRect(0, 0, size, size);
    const lines = (n, vertical) => {
      for (let i = 1; i < n; i++) {
        const at = Math.round((i * size) / n) + 0.5;
        if (vertical) {
          ctx.moveTo(at, 0);
          ctx.lineTo(at, size);
        } else {
          ctx.moveTo(0, at);
          ctx.lineTo(size, at);
        }
      }
    };
    if (p.cols && Math.max(p.cols, p.rows) <= size / 3) {
      ctx.beginPath();
      ctx.strokeStyle = COLORS.grid;
      ctx.lineWidth = 1;
      lines(p.cols, true);
      lines(p.rows, false);
      ctx.stroke();
    }
    const radius = Math.max(ratio, Math.min(6 * ratio, (0.22 * size) / Math.sqrt(p.show)));
    const squares = radius * 2 < 2.5 * ratio; // many points: squares cost far less than arcs and look the same
    const side = Math.max(1, Math.round(radius * 2));
    // Dots that would cover more than 40% of the square are made fainter, so 2^20 samples are grey, not a block.
    const area = p.show * (squares ? side * side : Math.PI * radius * radius);
    ctx.globalAlpha = Math.min(1, (0.4 * size * size) / area);
    const dots = (from, to, color) => {
      ctx.fillStyle = color;
      if (squares) {
        for (let i = from; i < to; i++) {
          ctx.fillRect(Math.floor(drawn.xs[i] * size), Math.floor((1 - drawn.ys[i]) * size), side, side);
        }
        return;
      }
      ctx.beginPath();
      for (let i = from; i < to; i++) {
        const x = drawn.xs[i] * size;
        const y = (1 - drawn.ys[i]) * size; // y grows upwards, as in ppj plot
        ctx.moveTo(x + radius, y);
        ctx.arc(x, y, radius, 0, 2 * Math.PI);
      }
      ctx.fill();
    };
    dots(0, p.fresh, COLORS.ink);
    dots(p.fresh, p.show, COLORS.fresh);
    ctx.globalAlpha = 1;
  }

  // Where the drawing is on the page (CSS pixels, inside the border), once the page around it is laid out.
  function markRect() {
    const canvas = $("plot");
    const box = canvas.getBoundingClientRect();
    const at = [box.left + window.scrollX + canvas.clientLeft, box.top + window.scrollY + canvas.clientTop];
    canvas.dataset.rect = [...at, canvas.clientWidth, canvas.clientHeight].map(Math.round).join(",");
  }

  function cellsText(p) {
    if (!p.cols) return "";
    const counts = new Uint32Array(p.cols * p.rows);
    for (let i = 0; i < p.show; i++) {
      const cx = Math.min(p.cols - 1, Math.floor(drawn.xs[i] * p.cols));
      const cy = Math.min(p.rows - 1, Math.floor(drawn.ys[i] * p.rows));
      counts[cy * p.cols + cx]++;
    }
    let low = Infinity;
    let high = 0;
    for (const c of counts) {
      low = Math.min(low, c);
      high = Math.max(high, c);
    }
    const cells = `${p.cols} \u00d7 ${p.rows} = ${plural(counts.length, "cell")}`;
    if (low === high) return `${cells}: each holds exactly ${plural(low, "sample")}.`;
    return `${cells}: each holds ${low} to ${high} samples.`;
  }

  function levelButtons(p) {
    const buttons = [];
    for (let n = 1; n <= p.count; n *= 4) buttons.push(n);
    if (buttons[buttons.length - 1] !== p.count) buttons.push(p.count);
    $("levels").replaceChildren(...buttons.map((n) => {
      const b = document.createElement("button");
      b.type = "button";
      b.textContent = String(n);
      b.dataset.show = String(n);
      b.setAttribute("aria-pressed", String(n === p.show));
      return b;
    }));
  }

  // Settings from a link can be anything: commands to copy are only made of digits and known names.
  function plainSettings() {
    return [state.count, state.seed, state.offset, state.dimensions].every(digits) && state.dtype in BYTES &&
      /^[A-Za-z0-9._-]{1,40}$/.test(state.algorithm);
  }

  function copyTexts() {
    const origin = location.origin;
    if (!plainSettings()) {
      for (const id of ["url", "curl", "python"]) $(id).textContent = "";
      $("url").removeAttribute("href");
      $("curl").textContent = "(no command for these settings: count, seed and offset are decimal digits)";
      return;
    }
    const query = apiQuery();
    const url = `${origin}/v1/samples?${query}`;
    $("url").href = url;
    $("url").textContent = url;
    $("curl").textContent = `curl '${url}'`;
    const shape = state.dimensions !== "1" ? `${state.count}, ${state.dimensions}, 2` : `${state.count}, 2`;
    const local = [state.count, state.seed];
    if (state.offset !== "0") local.push(`offset=${state.offset}`);
    if (state.dtype !== "float32") local.push(`dtype="${state.dtype}"`);
    if (state.algorithm !== DEFAULTS.algorithm) local.push(`algorithm="${state.algorithm}"`);
    if (state.dimensions !== "1") local.push(`dimensions=${state.dimensions}`);
    $("python").textContent = [
      "import urllib.request",
      "",
      "import numpy as np",
      "",
      `url = "${url}&format=bin"`,
      "with urllib.request.urlopen(url) as response:",
      `    samples = np.frombuffer(response.read(), dtype="${NUMPY[state.dtype]}").reshape(${shape})`,
      `# The same rows without a server: ppj.generate(${local.join(", ")})`,
    ].join("\n");
    const view = new URLSearchParams();
    for (const [key, value] of Object.entries(state)) {
      if (value !== DEFAULTS[key] || key === "count" || key === "seed") view.set(key, value);
    }
    const link = `${origin}/?${view.toString()}`;
    $("permalink").href = link;
    $("permalink").textContent = link;
    history.replaceState(null, "", `/?${view.toString()}`);
  }

  function render() {
    const p = prefix();
    draw(p);
    const show = $("show");
    show.max = String(p.count);
    show.value = String(p.show);
    $("shape-field").hidden = state.grid !== "elementary";
    $("shape").max = String(p.m);
    $("shape").value = String(p.a);
    levelButtons(p);
    const level = p.full ? `level ${p.k}` : `level ${p.k} and ${p.show - 4 ** p.k} of level ${p.k + 1}'s samples`;
    $("level-text").textContent = `Showing the first ${p.show} of ${p.count} samples: ${level}` +
      (p.fresh < p.show ? ` (the newest ${p.show - p.fresh} in colour).` : ".");
    $("cells-text").textContent = cellsText(p);
    const where = state.offset !== "0" ? ` offset ${state.offset}` : "";
    let pair = state.dimensions !== "1" ? `, pair ${state.pair} of ${state.dimensions}` : "";
    if (drawn.view !== "pair") {
      const [h, v] = VIEWS[drawn.view];
      pair = `, ${h}${drawn.pair} against ${v}${drawn.pair ^ 1} of ${state.dimensions} pairs`;
    }
    setStatus(`drew ${p.show} points of ${state.algorithm} seed ${state.seed}${where}${pair} ` +
      `(${state.dtype}, ${drawn.bytes} bytes fetched)`, "drawn");
    copyTexts();
    markRect();
  }

  function showCount(n) {
    if (!drawn) return;
    state.show = String(Math.max(1, Math.min(n, drawn.count)));
    render();
  }

  function stepLevel(up) {
    if (!drawn) return;
    const p = prefix();
    if (up) showCount(p.full && p.show > 1 ? Math.min(p.show * 4, p.count) : p.show === 1 ? 4 : 4 ** (p.k + 1));
    else showCount(p.full ? p.show / 4 : 4 ** p.k);
  }

  async function copy(text) {
    try {
      await navigator.clipboard.writeText(text);
      return true;
    } catch (error) {
      // No clipboard API (a page not in a secure context): the older way, through a selected text area.
    }
    const area = document.createElement("textarea");
    area.value = text;
    area.setAttribute("readonly", "");
    area.style.position = "fixed";
    area.style.opacity = "0";
    document.body.append(area);
    area.select();
    let done = false;
    try {
      done = document.execCommand("copy");
    } catch (error) {
      done = false;
    }
    area.remove();
    return done;
  }

  function wire() {
    $("controls").addEventListener("submit", (event) => {
      event.preventDefault();
      readControls();
      writeControls();
      load();
    });
    for (const id of ["dtype", "algorithm", "pair", "view", "dimensions", "count", "seed", "offset"]) {
      $(id).addEventListener("change", () => $("controls").requestSubmit());
    }
    $("random-seed").addEventListener("click", () => {
      const words = crypto.getRandomValues(new Uint32Array(2));
      $("seed").value = ((BigInt(words[0]) << 32n) | BigInt(words[1])).toString();
      $("controls").requestSubmit();
    });
    // A dragged slider fires faster than 2^20 points draw: one drawing a frame, of its latest value.
    let frame = 0;
    $("show").addEventListener("input", () => {
      if (!drawn) return;
      state.show = $("show").value;
      if (!frame) {
        frame = requestAnimationFrame(() => {
          frame = 0;
          if (drawn) render();
        });
      }
    });
    $("step-down").addEventListener("click", () => drawn && showCount(prefix().show - 1));
    $("step-up").addEventListener("click", () => drawn && showCount(prefix().show + 1));
    $("level-down").addEventListener("click", () => stepLevel(false));
    $("level-up").addEventListener("click", () => stepLevel(true));
    $("levels").addEventListener("click", (event) => {
      const n = event.target.dataset && event.target.dataset.show;
      if (n) showCount(Number(n));
    });
    $("grid").addEventListener("change", () => {
      state.grid = $("grid").value;
      state.a = "";
      if (drawn) render();
    });
    $("shape").addEventListener("input", () => {
      state.a = $("shape").value;
      if (drawn) render();
    });
    document.addEventListener("keydown", (event) => {
      if (event.target.closest("input, select, textarea")) return;
      const moves = { ArrowLeft: -1, ArrowRight: 1 };
      if (event.key in moves && drawn) showCount(prefix().show + moves[event.key]);
      else if (event.key === "PageUp") stepLevel(true);
      else if (event.key === "PageDown") stepLevel(false);
      else return;
      event.preventDefault();
    });
    for (const button of document.querySelectorAll("[data-copy]")) {
      button.addEventListener("click", async () => {
        const source = $(button.dataset.copy);
        const text = source.href && source.tagName === "A" ? source.href : source.textContent;
        const done = await copy(text);
        $("copied").textContent = done ? `copied the ${button.dataset.copy}` : "select the text and copy it";
      });
    }
    window.addEventListener("resize", () => drawn && render());
  }

  async function start() {
    readUrl();
    wire();
    await readInfo();
    writeControls();
    await load();
  }

  start();
})();
