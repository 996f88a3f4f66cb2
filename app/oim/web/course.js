// The course parts of the tour page: the controls a step asks for beside its live canvas, the
// single-pixel exercise, and the questions the page checks. The page's structure and the live
// canvases are live.js's; this file only fills the elements `oim tour` wrote for it:
//   <div class="course-controls" id="controls-N" data-controls="order intensity presets ambient_first">
//   <div class="course-pixel" id="pixel-N">                      the single-pixel exercise
//   <div class="quiz" id="quiz-N" data-kind="signs|passes|empty-map|choice|pixel-after-pass">
// The exercise and the questions need no WebGL: they work wherever scripts run. A control row is
// shown only once its step's canvas draws, so a page without WebGL has no dead controls.
(function () {
  "use strict";
  var LIVE = window.OIM_LIVE;
  var MAP_NAMES = ["Nx+", "Nx-", "Ny+", "Ny-", "Nz+", "Nz-"];

  function element(tag, className, text) {
    var e = document.createElement(tag);
    if (className) e.className = className;
    if (text !== undefined) e.textContent = text;
    return e;
  }

  function stepData(number) {
    return LIVE && LIVE.steps ? LIVE.steps.filter(function (s) { return s.number === number; })[0] : null;
  }

  function viewOf(number) {
    return LIVE && LIVE.views ? LIVE.views.filter(function (v) { return v.step.number === number; })[0] : null;
  }

  // --- the single-pixel arithmetic: one channel, white light and material, 8 bits -------------------
  function direction(azimuthDeg, elevationDeg) {  // around the vertical (y), then above the horizon
    var a = azimuthDeg * Math.PI / 180, e = elevationDeg * Math.PI / 180;
    return [Math.cos(e) * Math.sin(a), Math.sin(e), Math.cos(e) * Math.cos(a)];
  }

  function byte(x) { return Math.round(Math.min(Math.max(x, 0), 1) * 255); }

  // The six terms and both orders' passes: texel round(255 Ni±), colour round(255 |Li|), fragment
  // round(texel x colour / 255), the framebuffer clamped to [0, 255] after each pass.
  function workPixel(n, l) {
    var terms = [], additive = [], subtractive = [];
    for (var axis = 0; axis < 3; axis++) {
      for (var half = 0; half < 2; half++) {
        var index = 2 * axis + half, value = Math.max(half === 0 ? n[axis] : -n[axis], 0);
        var component = l[axis], lit = component > 0 ? 0 : 1;
        var sign = component === 0 ? 0 : half === lit ? 1 : -1;
        var texel = byte(value), colour = byte(Math.abs(component));
        var term = {map: index, name: MAP_NAMES[index], value: value, sign: sign, weight: Math.abs(component),
                    product: sign * Math.abs(component) * value, texel: texel, colour: colour,
                    fragment: Math.round(texel * colour / 255)};
        terms.push(term);
        if (sign > 0) additive.push(term);
        if (sign < 0) subtractive.push(term);
      }
    }
    function run(passes) {
      var framebuffer = 0;
      return passes.map(function (t) {
        var unclamped = framebuffer + t.sign * t.fragment;
        framebuffer = Math.min(Math.max(unclamped, 0), 255);
        return {term: t, before: unclamped - t.sign * t.fragment, unclamped: unclamped, after: framebuffer};
      });
    }
    var dot = n[0] * l[0] + n[1] * l[1] + n[2] * l[2];
    return {terms: terms, dot: dot, exact: 255 * Math.max(0, dot),
            orders: {"additive-first": run(additive.concat(subtractive)), "subtractive-first": run(subtractive.concat(additive))}};
  }

  function slider(box, id, label, min, max, value, onInput) {
    var row = element("label", "course-slider");
    row.appendChild(element("span", "course-slider-name", label));
    var input = element("input");
    input.type = "range"; input.min = min; input.max = max; input.step = 1; input.value = value; input.id = id;
    var shown = element("span", "course-slider-value", value + "°");
    input.addEventListener("input", function () { shown.textContent = input.value + "°"; onInput(); });
    row.appendChild(input);
    row.appendChild(shown);
    box.appendChild(row);
    return input;
  }

  function angles(v) {
    var length = Math.hypot(v[0], v[1], v[2]) || 1;
    return [Math.round(Math.atan2(v[0], v[2]) * 180 / Math.PI), Math.round(Math.asin(v[1] / length) * 180 / Math.PI)];
  }

  function PixelExercise(box) {
    var number = Number(box.dataset.step), step = stepData(number), self = this;
    this.box = box;
    this.listeners = [];
    box.innerHTML = "";
    box.appendChild(element("h3", "", "Your pixel"));
    var light = step && step.lights ? step.lights[0][0] : [0.6, -0.25, 0.75];
    var l0 = angles(light), id = "pixel-" + number;
    var sliders = element("div", "course-sliders");
    var redraw = function () { self.update(); };
    this.nAz = slider(sliders, id + "-n-az", "N around", -180, 180, -60, redraw);
    this.nEl = slider(sliders, id + "-n-el", "N above", -90, 90, 10, redraw);
    this.lAz = slider(sliders, id + "-l-az", "L around", -180, 180, l0[0], redraw);
    this.lEl = slider(sliders, id + "-l-el", "L above", -90, 90, l0[1], redraw);
    box.appendChild(sliders);
    this.vectors = element("p", "course-vectors");
    box.appendChild(this.vectors);
    this.bars = element("div", "course-bars");
    box.appendChild(this.bars);
    this.tables = element("div", "course-orders");
    box.appendChild(this.tables);
    this.update();
  }

  PixelExercise.prototype.update = function () {
    var n = direction(Number(this.nAz.value), Number(this.nEl.value));
    var l = direction(Number(this.lAz.value), Number(this.lEl.value));
    var work = this.work = workPixel(n, l), id = this.box.id;
    var fmt = function (v) { return "(" + v.map(function (c) { return c.toFixed(3); }).join(", ") + ")"; };
    this.vectors.textContent = "N = " + fmt(n) + ",  L = " + fmt(l) + ",  L·N = " + work.dot.toFixed(3) +
      ",  exact 255 max(0, L·N) = " + work.exact.toFixed(1);
    this.vectors.dataset.dot = work.dot;
    this.vectors.dataset.exact = work.exact;
    this.bars.innerHTML = "";
    work.terms.forEach(function (t) {
      var row = element("div", "course-bar-row");
      row.dataset.map = t.name;
      row.dataset.product = t.product;
      row.appendChild(element("span", "course-bar-name", t.name));
      var track = element("span", "course-bar-track");
      var bar = element("span", "course-bar " + (t.sign > 0 ? "add" : t.sign < 0 ? "subtract" : "none"));
      bar.style.width = (100 * Math.abs(t.product)) + "%";
      track.appendChild(bar);
      row.appendChild(track);
      row.appendChild(element("span", "course-bar-value", t.sign === 0 ? "L" + "xyz"[t.map >> 1] + " = 0: no pass" :
        (t.sign > 0 ? "+ " : "- ") + t.weight.toFixed(3) + " × " + t.value.toFixed(3) + " = " + (t.product + 0).toFixed(3)));
      this.bars.appendChild(row);
    }, this);
    this.tables.innerHTML = "";
    [["additive-first", "additive first (as OIM draws)"], ["subtractive-first", "naive order (subtractive first)"]].forEach(function (o) {
      var passes = work.orders[o[0]];
      var column = element("div", "course-order");
      column.appendChild(element("h4", "", o[1]));
      var table = element("table", "course-passes");
      table.id = id + "-" + o[0];
      var head = element("tr");
      ["#", "map", "", "texel", "colour", "fragment", "unclamped", "after"].forEach(function (h) { head.appendChild(element("th", "", h)); });
      table.appendChild(head);
      passes.forEach(function (p, i) {
        var row = element("tr", p.unclamped < 0 ? "clamped" : "");
        row.dataset.after = p.after;
        row.dataset.unclamped = p.unclamped;
        row.dataset.fragment = p.term.fragment;
        [i + 1, p.term.name, p.term.sign > 0 ? "+" : "-", p.term.texel, p.term.colour, p.term.fragment, p.unclamped,
         p.after + (p.unclamped < 0 ? " (clamped at 0)" : p.unclamped > 255 ? " (clamped at 255)" : "")].forEach(function (c) {
          row.appendChild(element("td", "", String(c)));
        });
        table.appendChild(row);
      });
      column.appendChild(table);
      var result = passes.length ? passes[passes.length - 1].after : 0;
      var line = element("p", "course-result", "result " + result + " of 255; exact " + work.exact.toFixed(1) +
                         ", off by " + (result - work.exact).toFixed(1) + " LSB");
      line.id = id + "-result-" + o[0];
      line.dataset.value = result;
      column.appendChild(line);
      this.tables.appendChild(column);
    }, this);
    this.listeners.forEach(function (f) { f(); });
  };

  // The framebuffer after pass k of `order`, or null when that order has fewer passes.
  PixelExercise.prototype.after = function (order, k) {
    var passes = this.work.orders[order];
    return k >= 1 && k <= passes.length ? passes[k - 1].after : null;
  };

  // --- questions ------------------------------------------------------------------------------------
  // Each returns {build(box) -> reader, answer() -> what is right, check(reader) -> true/false}.
  function signsAnswer(step) {
    return MAP_NAMES.map(function (_, index) {
      var pass = step.plan.filter(function (s) { return s.map === index && s.light === 0; })[0];
      if (!pass || pass.skipped) return "not drawn";
      return pass.blend === "add" ? "added" : "subtracted";
    });
  }

  function selectOf(options) {
    var select = element("select");
    [""].concat(options).forEach(function (o) {
      var option = element("option", "", o || "choose");
      option.value = o;
      select.appendChild(option);
    });
    return select;
  }

  function Quiz(box, exercises) {
    var kind = box.dataset.kind, number = Number(box.dataset.step), step = stepData(number), self = this;
    this.box = box;
    this.kind = kind;
    var form = element("div", "quiz-form");
    var inputs = [];
    if (kind === "choice") {
      var list = box.querySelector(".quiz-choices");
      Array.prototype.forEach.call(list ? list.children : [], function (item, index) {
        var radio = element("input");
        radio.type = "radio"; radio.name = "quiz-" + number; radio.value = index;
        var label = element("label", "quiz-choice");
        label.appendChild(radio);
        label.appendChild(document.createTextNode(" " + item.textContent));
        form.appendChild(label);
        inputs.push(radio);
      });
      if (list) list.hidden = true;
      this.answer = function () { return Number(box.dataset.answer); };
      this.given = function () {
        var chosen = inputs.filter(function (r) { return r.checked; })[0];
        return chosen ? Number(chosen.value) : null;
      };
      this.describe = function (a) { return inputs[a] ? inputs[a].parentNode.textContent.trim() : String(a); };
    } else if (kind === "signs") {
      MAP_NAMES.forEach(function (name) {
        var label = element("label", "quiz-sign", name + " ");
        var select = selectOf(["added", "subtracted", "not drawn"]);
        select.dataset.map = name;
        label.appendChild(select);
        form.appendChild(label);
        inputs.push(select);
      });
      this.answer = function () { return signsAnswer(step); };
      this.given = function () { return inputs.map(function (s) { return s.value; }); };
      this.describe = function (a) { return a.map(function (v, i) { return MAP_NAMES[i] + " " + v; }).join(", "); };
    } else if (kind === "empty-map") {
      var select = selectOf(MAP_NAMES);
      form.appendChild(select);
      inputs.push(select);
      this.answer = function () {
        return MAP_NAMES.filter(function (_, i) { return step.map_max[i] <= 0; });
      };
      this.given = function () { return select.value; };
      this.describe = function (a) { return a.join(" or "); };
    } else {  // passes, pixel-after-pass: a number
      var field = element("input");
      field.type = "number"; field.min = 0; field.max = 255; field.step = 1;
      form.appendChild(field);
      inputs.push(field);
      this.given = function () { return field.value === "" ? null : Number(field.value); };
      this.describe = function (a) { return a === null ? "no such pass" : String(a); };
      if (kind === "passes") {
        this.answer = function () { return step.plan.filter(function (s) { return !s.skipped; }).length; };
      } else {
        var exercise = exercises[number];
        var k = Number(box.dataset.pass), order = box.dataset.order;
        this.answer = function () { return exercise ? exercise.after(order, k) : null; };
        if (exercise) exercise.listeners.push(function () { self.feedback.textContent = ""; self.feedback.className = "quiz-feedback"; });
      }
    }
    var check = element("button", "quiz-check", "Check");
    var reveal = element("button", "quiz-reveal", "Show the answer");
    this.feedback = element("p", "quiz-feedback");
    check.onclick = function () { self.check(); };
    reveal.onclick = function () {
      self.feedback.className = "quiz-feedback shown";
      self.feedback.textContent = "The answer: " + self.describe(self.answer()) + ".";
    };
    form.appendChild(check);
    form.appendChild(reveal);
    var hint = box.querySelector(".quiz-hint");
    box.insertBefore(form, hint);
    box.insertBefore(this.feedback, hint);
    this.inputs = inputs;
  }

  Quiz.prototype.right = function () {
    var given = this.given(), answer = this.answer();
    if (given === null || given === "") return null;
    if (Array.isArray(answer) && this.kind === "empty-map") return answer.indexOf(given) >= 0;
    if (Array.isArray(answer)) return given.length === answer.length && given.every(function (g, i) { return g === answer[i]; });
    return given === answer;
  };

  Quiz.prototype.check = function () {
    var right = this.right();
    if (right === null) {
      this.feedback.className = "quiz-feedback";
      this.feedback.textContent = "Give an answer first.";
    } else {
      this.feedback.className = "quiz-feedback " + (right ? "right" : "wrong");
      this.feedback.textContent = right ? "Right." : "Not yet: open the hint below and try again.";
    }
    this.box.dataset.result = right === null ? "" : right ? "right" : "wrong";
  };

  // --- the controls beside a live canvas --------------------------------------------------------------
  function relight(view) {
    view.moved = true;  // the page plans the light itself from here on (plan.js)
    view.draw();
  }

  function Controls(box) {
    var number = Number(box.dataset.step), view = viewOf(number);
    if (!view) return;  // no live canvas (no WebGL2): no controls
    var step = view.step;
    box.dataset.controls.split(" ").forEach(function (name) {
      if (name === "order") {
        var label = element("label", "course-toggle");
        var order = element("input");
        order.type = "checkbox"; order.className = "course-order-toggle";
        order.checked = step.order === "subtractive-first";
        order.onchange = function () { step.order = order.checked ? "subtractive-first" : "additive-first"; relight(view); };
        label.appendChild(order);
        label.appendChild(document.createTextNode(" naive order (subtractive passes first)"));
        box.appendChild(label);
      } else if (name === "ambient_first") {
        var label2 = element("label", "course-toggle");
        var first = element("input");
        first.type = "checkbox"; first.className = "course-ambient-toggle";
        first.checked = !!step.ambient_first;
        first.onchange = function () { step.ambient_first = first.checked; relight(view); };
        label2.appendChild(first);
        label2.appendChild(document.createTextNode(" ambient first, as the original"));
        box.appendChild(label2);
      } else if (name === "intensity") {
        var row = element("label", "course-slider");
        row.appendChild(element("span", "", "intensity "));
        var input = element("input");
        input.type = "range"; input.min = 0; input.max = 3; input.step = 0.05; input.value = step.intensity;
        input.className = "course-intensity";
        var shown = element("span", "", Number(step.intensity).toFixed(2));
        input.oninput = function () {
          var k = Number(input.value);
          shown.textContent = k.toFixed(2);
          view.lights.forEach(function (light, i) { light[1] = step.light_colours[i].map(function (c) { return c * k; }); });
          relight(view);
        };
        row.appendChild(input);
        row.appendChild(shown);
        box.appendChild(row);
      } else if (name === "presets") {
        box.appendChild(element("span", "", "light 1 from "));
        [["+X", [1, 0, 0]], ["+Y", [0, 1, 0]], ["+Z", [0, 0, 1]], ["-Y", [0, -1, 0]], ["(1, 1, 1)", [1, 1, 1]]].forEach(function (p) {
          var button = element("button", "course-preset", p[0]);
          button.onclick = function () { view.lights[0][0] = p[1].slice(); relight(view); };
          box.appendChild(button);
        });
      }
    });
    // Shown once the canvas draws: before that (or without a context) the controls would do nothing.
    var timer = setInterval(function () {
      if (view.gl && view.accumulation) { box.hidden = false; clearInterval(timer); }
    }, 300);
  }

  function main() {
    var exercises = {};
    Array.prototype.forEach.call(document.querySelectorAll(".course-pixel"), function (box) {
      exercises[Number(box.dataset.step)] = new PixelExercise(box);
    });
    var quizzes = [];
    Array.prototype.forEach.call(document.querySelectorAll(".quiz"), function (box) { quizzes.push(new Quiz(box, exercises)); });
    Array.prototype.forEach.call(document.querySelectorAll(".course-controls"), function (box) { Controls(box); });
    window.OimCourse = {exercises: exercises, quizzes: quizzes};  // for a test page's script and a curious student's console
  }

  // After live.js has made its views (it starts on DOMContentLoaded too; this file loads before it).
  var later = function () { setTimeout(main, 0); };
  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", later);
  else later();
})();
