// The console's shared script: the unread-notifications badge, polled.
"use strict";
(function () {
  const badge = document.getElementById("badge");
  if (!badge) return;
  async function poll() {
    try {
      const r = await fetch("/api/notifications", { credentials: "same-origin", headers: { accept: "application/json" } });
      if (r.ok) {
        const n = (await r.json()).unread;
        badge.textContent = String(n);
        badge.hidden = !n;
      }
    } catch (e) { /* the server is restarting: try again later */ }
  }
  poll();
  setInterval(poll, 3000);
})();
