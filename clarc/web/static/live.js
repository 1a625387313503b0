// The live view of a running session: server-sent events, the camera frame,
// and Pause / Resume / Stop (which edit the DSR on the server). Text is set
// with textContent only: what a patient says is data, never markup.
"use strict";
(function () {
  const root = document.getElementById("live");
  if (!root) return;
  const sid = root.dataset.session;
  const csrf = document.querySelector('meta[name="csrf-token"]').content;
  const $ = (id) => document.getElementById(id);
  function clock(t) {
    const m = Math.floor(t / 60), s = Math.floor(t % 60);
    return String(m).padStart(2, "0") + ":" + String(s).padStart(2, "0");
  }
  let shown = 0;
  function render(v) {
    $("status").textContent = v.paused ? "paused" : v.status;
    $("time").textContent = clock(v.time);
    $("item").textContent = v.item || "";
    $("saying").textContent = v.saying || "";
    $("patient").textContent = (v.patient || "") + (v.waiting ? " · the robot waits for the answer" : "");
    $("plan").textContent = (v.plan || "") + (v.replans ? " · " + v.replans + " replans" : "");
    $("progress").max = Math.max(1, v.items);
    $("progress").value = v.done;
    $("count").textContent = v.done + " of " + v.items + " items";
    const list = $("transcript");
    if (v.transcript.length < shown) { list.replaceChildren(); shown = 0; }
    for (const line of v.transcript.slice(shown)) {
      const li = document.createElement("li");
      li.textContent = line;
      list.appendChild(li);
    }
    if (v.transcript.length > shown) list.scrollTop = list.scrollHeight;
    shown = v.transcript.length;
    const over = !(v.status === "running" || v.status === "starting" || v.status === "pairing");
    for (const b of ["pause", "resume", "stop"]) $(b).disabled = over;
    $("results").hidden = !over;
    if (v.error) { $("error").textContent = v.error; $("error").hidden = false; }
    if (over && source) { source.close(); source = null; }
  }
  // How long each change took from the DSR to this page (ms; tools/bench_console.py reads it).
  window.clarcDelays = [];
  let source = new EventSource("/api/live/" + sid + "/events");
  source.onmessage = (e) => {
    const v = JSON.parse(e.data);
    render(v);
    if (v.stamp) window.clarcDelays.push(Date.now() - v.stamp * 1000);
  };
  source.onerror = () => { /* EventSource reconnects by itself */ };
  for (const b of document.querySelectorAll("button[data-action]")) {
    b.addEventListener("click", async () => {
      const body = new URLSearchParams({ reason: $("reason").value });
      const r = await fetch("/api/live/" + sid + "/" + b.dataset.action, {
        method: "POST", credentials: "same-origin", body,
        headers: { "X-CSRF-Token": csrf, "content-type": "application/x-www-form-urlencoded" } });
      if (!r.ok) {
        let msg = r.status + "";
        try { msg = (await r.json()).error; } catch (e) { /* not JSON */ }
        $("error").textContent = msg; $("error").hidden = false;
      }
    });
  }
  const img = $("frame");
  setInterval(() => {
    if (source === null) return;
    const next = new Image();
    next.onload = () => { img.src = next.src; };
    next.src = "/api/live/" + sid + "/frame.jpg?t=" + Date.now();
  }, 1000);
})();
