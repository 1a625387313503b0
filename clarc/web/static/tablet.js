// The patient's tablet (clarc.web.tablet): polls the robot's tablet state, shows it, and
// sends presses and drawings. Plain JavaScript, no library; every text from the robot is set
// with textContent (a question may hold anything, "<script>" included).
"use strict";

(function () {
  const root = document.getElementById("tablet");
  if (!root) {
    return; // the pairing form or "no test here": nothing to run
  }
  const base = root.dataset.base;
  const csrf = root.dataset.csrf;
  const words = root.dataset;
  const title = document.getElementById("title");
  const text = document.getElementById("text");
  const options = document.getElementById("options");
  const drawing = document.getElementById("drawing");
  const canvas = document.getElementById("canvas");
  const feedback = document.getElementById("feedback");
  let version = null; // the first poll answers at once, with the state to show
  let strokes = [];
  let stroke = null;
  let reenable = null;

  const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

  function say(message) {
    feedback.textContent = message || "";
  }

  function render(state) {
    version = state.version;
    title.textContent = state.title || "";
    title.hidden = !state.title;
    text.textContent = state.shown ? state.text : (state.closed ? words.over : words.waiting);
    text.hidden = state.shown && !state.text;
    options.replaceChildren();
    state.options.forEach((label, i) => {
      const button = document.createElement("button");
      button.type = "button";
      button.className = "option";
      const number = document.createElement("span");
      number.className = "number";
      number.textContent = String(i + 1);
      const name = document.createElement("span");
      name.className = "label";
      name.textContent = label;
      button.append(number, name);
      button.addEventListener("click", () => press(i + 1, label, button));
      options.append(button);
    });
    enable(true); // a new screen: its buttons (and the canvas's) can be pressed
    drawing.hidden = !state.canvas;
    if (state.canvas) {
      canvas.width = state.canvas_size[0];
      canvas.height = state.canvas_size[1];
      strokes = [];
      paint();
    }
    say("");
  }

  function enable(on) {
    for (const b of document.querySelectorAll("#tablet button")) {
      b.disabled = !on;
    }
  }

  async function send(path, body) {
    return fetch(base + path, {
      method: "POST",
      credentials: "same-origin",
      cache: "no-store",
      headers: {"Content-Type": "application/json", "Accept": "application/json", "X-CSRF-Token": csrf},
      body: JSON.stringify(body),
    });
  }

  async function answered(response, done) {
    if (response.ok) {
      say(done);
    } else if (response.status === 409) {
      say(words.moved);
    } else if (response.status === 401 || response.status === 403) {
      window.location.reload(); // unpaired (a new session): the pairing form
    } else {
      say(words.offline);
    }
  }

  async function press(option, label, button) {
    const at = version;
    enable(false);
    button.classList.add("pressed");
    try {
      await answered(await send("/press", {option: option, version: at}), words.pressed + " " + label);
    } catch (e) {
      say(words.offline);
    }
    // The robot may not take it (it was still speaking): the patient can press again.
    clearTimeout(reenable);
    reenable = setTimeout(() => {
      if (version === at) {
        enable(true);
        button.classList.remove("pressed");
      }
    }, 1500);
  }

  // -- the canvas: strokes in the canvas's own pixels (state.canvas_size) --------------

  function point(event) {
    const box = canvas.getBoundingClientRect();
    return [(event.clientX - box.left) * canvas.width / box.width,
            (event.clientY - box.top) * canvas.height / box.height];
  }

  function paint() {
    const g = canvas.getContext("2d");
    g.fillStyle = "#ffffff";
    g.fillRect(0, 0, canvas.width, canvas.height);
    g.strokeStyle = "#000000";
    g.lineWidth = 8;
    g.lineCap = "round";
    g.lineJoin = "round";
    for (const s of strokes) {
      g.beginPath();
      s.forEach(([x, y], i) => (i ? g.lineTo(x, y) : g.moveTo(x, y)));
      if (s.length === 1) {
        g.lineTo(s[0][0] + 0.1, s[0][1]);
      }
      g.stroke();
    }
  }

  canvas.addEventListener("pointerdown", (event) => {
    event.preventDefault();
    canvas.setPointerCapture(event.pointerId);
    stroke = [point(event)];
    strokes.push(stroke);
    paint();
  });
  canvas.addEventListener("pointermove", (event) => {
    if (stroke) {
      stroke.push(point(event));
      paint();
    }
  });
  for (const name of ["pointerup", "pointercancel"]) {
    canvas.addEventListener(name, () => { stroke = null; });
  }
  document.getElementById("again").addEventListener("click", () => {
    strokes = [];
    paint();
  });
  document.getElementById("done").addEventListener("click", async () => {
    enable(false);
    try {
      await answered(await send("/draw", {strokes: strokes, version: version}), words.sent);
    } catch (e) {
      say(words.offline);
      enable(true);
    }
  });

  // -- polling ---------------------------------------------------------------------

  async function poll() {
    for (;;) {
      const asked = Date.now();
      let pause = 0;
      let fresh = false;
      try {
        const since = version === null ? "" : String(version);
        const response = await fetch(base + "/state?since=" + since,
                                     {credentials: "same-origin", cache: "no-store",
                                      headers: {"Accept": "application/json"}});
        if (response.status === 401) {
          window.location.reload();
          return;
        }
        if (response.ok) {
          const state = await response.json();
          if (state.version !== version) {
            render(state);
            fresh = true;
          }
          if (state.closed) {
            pause = 5000;
          }
        } else if (response.status === 404) {
          render({version: null, shown: false, closed: false, title: "", text: "", options: [],
                  canvas: false});
          text.textContent = words.none;
          pause = 5000;
        } else {
          pause = 2000;
        }
      } catch (e) {
        say(words.offline);
        pause = 2000;
      }
      // An answer that came back at once with nothing new: do not hammer the robot.
      if (!pause && !fresh && Date.now() - asked < 250) {
        pause = 500;
      }
      if (pause) {
        await sleep(pause);
      }
    }
  }

  poll();
})();
