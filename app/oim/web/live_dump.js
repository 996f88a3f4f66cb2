// The live page's state as data: the `oim shot` arguments that draw it again, and (&dump=1) the state
// and the canvases in <pre> elements, for headless checks.
(function () {
  "use strict";
  var L = window.OimLive, StepView = L.StepView, element = L.element, PAGE_PRECISION = L.PAGE_PRECISION, W = window.OimWays;


  // The `oim shot` arguments of this state: the step's, with the lights, settings and pass cut now shown.
  StepView.prototype.shotArgs = function () {
    var step = this.step, settings = this.settings, rest = step.shot_rest_args.slice(), self = this;
    var set = function (flag, value) { var i = rest.indexOf(flag); if (i >= 0) rest[i + 1] = value; else rest.push(flag, value); };
    if (this.moved) {
      set("--order", settings.order);
      set("--precision", PAGE_PRECISION[settings.precision]);
      set("--filtering", settings.filtering);
      set("--intensity", String(settings.intensity));
      set("--ambient", settings.ambient.map(String).join(","));
      var first = rest.indexOf("--ambient-first");
      if (step.ambient_first && first < 0) rest.push("--ambient-first");
      if (!step.ambient_first && first >= 0) rest.splice(first, 1);
    }
    if (this.settings.way !== "blend") rest.push("--strategy", this.settings.way);
    var drawn = this.current.filter(function (s) { return !s.skipped; }).length;
    if (drawn < this.drawnTotal) rest.push("--stop-after-pass", String(drawn));
    var lightArgs = this.lights.map(function (l, i) {
      return "--light=" + l[0].map(String).join(",") + "@" + self.step.light_colours[i].map(String).join(",");
    });
    return step.shot_model_args.concat(lightArgs, rest);
  };

  StepView.prototype.state = function () {
    var step = this.step, lights = this.lights, e = this.errors;
    var plan = this.current, drawn = plan.filter(function (s) { return !s.skipped; }).length;
    var metric = function (m) { return {max_lsb: m.max_lsb, rmse_lsb: m.rmse_lsb, p99_lsb: m.p99_lsb}; };
    return {step: step.number, drawn: drawn, passes: this.drawnTotal, shown: this.shown === undefined ? null : this.shown,
            filter: this.settings.filtering === "bilinear" ? "fixed-point" : "browser", light_world: lights[0][0], light_object: this.objectLights()[0][0],
            target: this.accumulation.format, reference_target: this.referenceTarget.format, settings: this.settings,
            size: step.size, map_size: step.map_size, step_map_size: step.step_map_size, shot_args: this.shotArgs(),
            shot_reproduces: true,  // shot_args hold the zoom, and --stop-after-pass cuts the passes as the slider does
            covered: e.oim.covered, error: {oim: metric(e.oim), vertex: metric(e.vertex)}, heatmap: this.heat,
            probe: this.probe ? {pixel: this.probe, after_each_pass: this.probeValues, passes: this.probeRows} : null,
            plan: plan.map(function (s) { return {map: s.map, blend: s.blend, gpu_colour: s.gpu, light: s.light, skipped: s.skipped}; }),
            draws: W.handles(this.settings.way) ? W.describe(this.settings.way, plan) : null};  // a way of ways.js: its draws
  };

  // <pre id="oim-state"> and the canvases as data URLs, replaced after every redraw.
  StepView.prototype.dump = function () {
    [["oim-state", JSON.stringify(this.state())], ["oim-canvas", this.canvas.toDataURL("image/png")],
     ["oim-canvas-vertex", this.vertexCanvas.toDataURL("image/png")], ["oim-canvas-reference", this.referenceCanvas.toDataURL("image/png")],
     ["oim-canvas-heatmap", this.heatFigure.hidden ? "" : this.heatCanvas.toDataURL("image/png")]].forEach(function (item) {
      var pre = document.getElementById(item[0]);
      if (!pre) {
        pre = element("pre");
        pre.id = item[0];
        document.body.appendChild(pre);
      }
      pre.textContent = item[1];
    });
    document.body.setAttribute("data-oim-dumps", String(Number(document.body.getAttribute("data-oim-dumps") || 0) + 1));
  };
})();
