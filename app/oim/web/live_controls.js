// The live page: the light dragged or turned with the keys on a step's canvas, the passes stepped,
// and the tour bar: n / p (PageDown / PageUp) step the tour, f presents one step full screen, Esc leaves.
(function () {
  "use strict";
  var L = window.OimLive, StepView = L.StepView, element = L.element;
  var PROBE_CROSS = "#ffd640";
  var KEY_STEP_DEG = 5;  // one arrow key press turns the light by this much

  // Light and probe marks on a 2D canvas above the OIM one, which stays the picture itself.
  StepView.prototype.drawOverlay = function () {
    var c = this.overlay.getContext("2d"), w = this.overlay.width, h = this.overlay.height;
    c.clearRect(0, 0, w, h);
    var eye = this.eyeLight(), n = Math.hypot(eye[0], eye[1], eye[2]) || 1;
    var x = eye[0] / n, y = eye[1] / n, r = Math.hypot(x, y);
    if (eye[2] < 0 && r > 0) { x = x / r * (2 - r); y = y / r * (2 - r); }  // behind: past the rim
    var px = (x * 0.5 + 0.5) * w, py = (0.5 - y * 0.5) * h;
    c.strokeStyle = "rgba(255,214,64,0.35)";
    c.beginPath(); c.arc(w / 2, h / 2, w / 2 - 1, 0, 2 * Math.PI); c.stroke();
    c.fillStyle = c.strokeStyle = PROBE_CROSS;
    c.beginPath(); c.arc(Math.min(Math.max(px, 6), w - 6), Math.min(Math.max(py, 6), h - 6), 5, 0, 2 * Math.PI);
    if (eye[2] >= 0) c.fill(); else c.stroke();
    if (this.probe) {
      var p = this.probe;
      c.fillStyle = PROBE_CROSS;
      [[3, 0], [-8, 0], [0, 3], [0, -8]].forEach(function (o) { c.fillRect(p[0] + o[0], p[1] + o[1], o[0] ? 6 : 1, o[1] ? 6 : 1); });
    }
  };

  // The first light in eye space (the view matrix is world to eye; its transpose eye to world).
  StepView.prototype.eyeLight = function () {
    var v = this.step.view, l = this.lights[0][0];
    return [0, 1, 2].map(function (row) { return v[row] * l[0] + v[4 + row] * l[1] + v[8 + row] * l[2]; });
  };

  StepView.prototype.setEyeLight = function (eye) {
    var v = this.step.view;
    this.lights[0][0] = [0, 1, 2].map(function (col) { return v[4 * col] * eye[0] + v[4 * col + 1] * eye[1] + v[4 * col + 2] * eye[2]; });
    this.moved = true;
  };

  // Pointer position to a light direction: the disc of the canvas is the hemisphere towards the
  // viewer; the ring past its rim (out to twice the radius) the hemisphere behind.
  StepView.prototype.lightFromPointer = function (event) {
    var rect = this.canvas.getBoundingClientRect();
    var x = (event.clientX - rect.left) / rect.width * 2 - 1, y = 1 - (event.clientY - rect.top) / rect.height * 2;
    var r = Math.min(Math.hypot(x, y), 2), eye;
    if (r <= 1) eye = [x, y, Math.sqrt(1 - r * r)];
    else { var s = (2 - r) / r; eye = [x * s, y * s, -Math.sqrt(Math.max(0, 1 - (2 - r) * (2 - r)))]; }
    return eye;
  };

  // Drawn at most once a frame while the pointer or a held key moves the light.
  StepView.prototype.drawSoon = function () {
    var self = this;
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(function () { self.pending = false; self.draw(); });
  };

  // Pointer events: a mouse, a finger or a pen drags the light (touch-action: none on the overlay).
  StepView.prototype.bindPointer = function () {
    var self = this, down = null;
    this.overlay.addEventListener("pointerdown", function (e) {
      down = [e.clientX, e.clientY, false];
      self.overlay.setPointerCapture(e.pointerId);
      self.overlay.focus({preventScroll: true});
    });
    this.overlay.addEventListener("pointermove", function (e) {
      if (!down) return;
      if (Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 3) down[2] = true;
      if (down[2]) { self.setEyeLight(self.lightFromPointer(e)); self.lastPointer = e.pointerType; self.drawSoon(); }
    });
    var up = function (e) {
      if (down && !down[2] && e.type === "pointerup") {
        var rect = self.canvas.getBoundingClientRect();
        self.probe = [Math.floor((e.clientX - rect.left) / rect.width * self.step.size[0]), Math.floor((e.clientY - rect.top) / rect.height * self.step.size[1])];
        self.draw();
      }
      down = null;
    };
    this.overlay.addEventListener("pointerup", up);
    this.overlay.addEventListener("pointercancel", up);
  };

  // Arrow keys turn the light about the eye's axes; [ and ] step the passes; Enter probes the centre.
  StepView.prototype.bindKeys = function () {
    var self = this;
    this.overlay.addEventListener("keydown", function (e) {
      var turn = {ArrowLeft: [1, -1], ArrowRight: [1, 1], ArrowUp: [0, 1], ArrowDown: [0, -1]}[e.key];
      if (turn && !e.altKey && !e.ctrlKey && !e.metaKey) {
        self.turnLight(turn[0], turn[1] * KEY_STEP_DEG * Math.PI / 180);
      } else if (e.key === "[" || e.key === "]") {
        var now = self.shown === null || self.shown === undefined ? self.drawnTotal : self.shown;
        var next = Math.min(Math.max(now + (e.key === "]" ? 1 : -1), 0), self.drawnTotal);
        self.shown = next >= self.drawnTotal ? null : next;
        self.draw();
      } else if (e.key === "Enter") {
        self.probe = [self.step.size[0] >> 1, self.step.size[1] >> 1];
        self.draw();
      } else {
        return;
      }
      e.preventDefault();
      e.stopPropagation();
    });
  };

  // axis 1: about the eye's up (left and right), 0: about its right (up and down).
  StepView.prototype.turnLight = function (axis, angle) {
    var e = this.eyeLight(), c = Math.cos(angle), s = Math.sin(angle);
    var turned = axis === 1 ? [c * e[0] + s * e[2], e[1], -s * e[0] + c * e[2]] : [e[0], c * e[1] + s * e[2], -s * e[1] + c * e[2]];
    this.setEyeLight(turned);
    this.drawSoon();
  };


  // --- the page: steps, keys, the counter, presenter mode ------------------------------------------
  function Tour(views) {
    var self = this;
    this.views = views;
    this.sections = Array.prototype.slice.call(document.querySelectorAll("section[id^=step-]"));
    this.current = 0;
    var bar = this.bar = element("nav", "oim-tourbar");
    bar.setAttribute("aria-label", "tour");
    var button = function (text, title, onclick) {
      var b = element("button", "", text);
      b.type = "button"; b.title = title; b.onclick = onclick;
      bar.appendChild(b);
      return b;
    };
    button("\u2190", "previous step (p, PageUp)", function () { self.go(self.current - 1); });
    this.counter = element("span", "oim-counter");
    this.counter.id = "oim-step-counter";
    this.counter.setAttribute("aria-live", "polite");
    bar.appendChild(this.counter);
    button("\u2192", "next step (n, PageDown)", function () { self.go(self.current + 1); });
    this.presentButton = button("present", "one step full screen (f); Esc leaves", function () { self.present(!self.presenting); });
    document.body.appendChild(bar);
    document.addEventListener("keydown", function (e) { self.key(e); });
    window.addEventListener("scroll", function () { if (!self.presenting) self.follow(); }, {passive: true});
    this.follow();
  }

  Tour.prototype.key = function (e) {
    var t = e.target, tag = t && t.tagName;
    if (e.altKey || e.ctrlKey || e.metaKey || tag === "INPUT" || tag === "SELECT" || tag === "TEXTAREA") return;
    var inCanvas = t && t.classList && t.classList.contains("live-overlay");
    var next = e.key === "n" || e.key === "PageDown" || this.presenting && !inCanvas && (e.key === "ArrowRight" || e.key === " ");
    var previous = e.key === "p" || e.key === "PageUp" || this.presenting && !inCanvas && e.key === "ArrowLeft";
    if (next) this.go(this.current + 1);
    else if (previous) this.go(this.current - 1);
    else if (e.key === "f") this.present(!this.presenting);
    else if (e.key === "Escape" && this.presenting) this.present(false);
    else return;
    e.preventDefault();
  };

  Tour.prototype.go = function (index) {
    this.current = Math.min(Math.max(index, 0), this.sections.length - 1);
    var section = this.sections[this.current];
    this.sections.forEach(function (s, i) { s.classList.toggle("oim-current", i === this.current); }, this);
    if (this.presenting) window.scrollTo(0, 0);
    else section.scrollIntoView();
    if (window.history && window.history.replaceState) window.history.replaceState(null, "", "#" + section.id);
    this.show();
  };

  // The step whose section holds the top third of the window.
  Tour.prototype.follow = function () {
    var line = window.innerHeight / 3, found = 0;
    this.sections.forEach(function (s, i) { if (s.getBoundingClientRect().top <= line) found = i; });
    this.current = found;
    this.show();
  };

  Tour.prototype.show = function () {
    this.counter.textContent = "step " + (this.current + 1) + " of " + this.sections.length;
  };

  // Presenter mode: only the current step, the width of the window, as reveal.js shows a slide.
  Tour.prototype.present = function (on) {
    this.presenting = on;
    document.body.classList.toggle("oim-presenting", on);
    this.presentButton.textContent = on ? "leave (Esc)" : "present";
    this.go(this.current);
  };

  L.Tour = Tour;
})();
