// The live tour page: each step's three ways of lighting drawn in the browser, as `oim shot --mode all`
// draws them: per-vertex (vertex_lit.glsl), OIM (the passes blended ONE, ONE with FUNC_ADD or
// FUNC_REVERSE_SUBTRACT into an 8-bit framebuffer, or a float one clamped once at the end, as
// OimMode draws them) and the per-pixel float reference (reference.glsl), with the error of OIM and
// per-vertex against the float reference (max, RMSE, p99 in 8-bit LSB) and a heatmap.
// The parts it uses are the live_*.js scripts loaded before it (live_context.js says which is which).
//
// Everything comes from steps.js and model-K.js, written by `oim tour`: the plan, the matrices,
// the pass colours, the shaders' text. Only a moved light or a changed setting is planned here (plan.js).
// URL: ?step=N&light=X,Y,Z&passes=K&probe=X,Y&present=1 (&dump=1 writes <pre id="oim-state">,
// <pre id="oim-canvas">, <pre id="oim-canvas-vertex"> and <pre id="oim-canvas-reference">, again after every redraw).
// Keys: arrows move the light of the focused canvas, [ and ] step the passes; n / p (PageDown /
// PageUp) step the tour; f presents one step full screen (arrows, space step it there), Esc leaves.
(function () {
  "use strict";
  var LIVE = window.OIM_LIVE, P = window.OimPlan, G = window.OimGl, L = window.OimLive;
  var params = new URLSearchParams(window.location.search);

  function fromUrl(view) {
    var light = params.get("light"), passes = params.get("passes");
    if (light) {
      var v = light.split(",").map(Number);
      if (v.length === 3 && v.every(isFinite) && Math.hypot(v[0], v[1], v[2]) > 0) { view.lights[0][0] = v; view.moved = true; }
    }
    if (passes !== null && passes !== "" && isFinite(Number(passes))) view.shown = Math.max(0, Math.floor(Number(passes)));
    var probe = (params.get("probe") || "").split(",").map(Number);  // probe=X,Y: pixels from the left and the top
    if (probe.length === 2 && probe.every(function (c) { return isFinite(c) && c >= 0; })) {
      view.probe = [Math.min(Math.floor(probe[0]), view.step.size[0] - 1), Math.min(Math.floor(probe[1]), view.step.size[1] - 1)];
    }
  }


  function main() {
    if (!LIVE || !P || !G || !L) return;
    var wanted = Number(params.get("step")) || null, dump = params.get("dump") === "1";
    var boxes = LIVE.steps.map(function (step) { return [document.getElementById("live-" + step.number), step]; }).filter(function (b) { return b[0]; });
    var renderer = window.WebGL2RenderingContext ? new L.Renderer() : null;
    LIVE.renderer = renderer;
    var views = boxes.map(function (b) { return new L.StepView(b[0], b[1], renderer); });
    LIVE.views = views;  // for a test page's script, and for a curious student's console
    var tour = LIVE.tour = new L.Tour(views);
    if (!renderer || !renderer.gl) {
      var why = window.WebGL2RenderingContext ? "This browser gives the page no WebGL2 context (WebGL is off or the GPU is blocked)" :
        "This browser has no WebGL2";
      views.forEach(function (v) { v.withoutWebgl(why); });
      document.body.classList.add("oim-no-webgl");
      return;
    }
    document.body.classList.add("oim-live");
    // Restored: the steps in sight draw again (the others keep their pictures, and make their GL
    // resources again when they next draw).
    renderer.restoredListeners.push(function () { views.forEach(function (v) { if (v.arrays && v.inSight) v.draw(); }); });
    var started = function (view) {
      if (!view.starting) view.starting = view.start();
      return view.starting;
    };
    var target = views.filter(function (v) { return v.step.number === wanted; })[0];
    if (dump) {
      target = target || views[0];
      target.dumping = true;
    }
    if (target) {
      fromUrl(target);
      tour.current = views.indexOf(target);
      target.inSight = true;
      if (params.get("present") === "1" && !dump) tour.present(true);  // before it starts: presenting, it is not scrolled to
      started(target).then(function () { if (!dump && !tour.presenting) target.section.scrollIntoView(); });
      if (dump) return;  // headless checks want the one canvas, soon
    }
    if (!target && params.get("present") === "1") tour.present(true);
    // The others start when first scrolled into sight: drawing 23 steps at once would hold up the page.
    var observer = new IntersectionObserver(function (entries) {
      entries.forEach(function (entry) {
        views.forEach(function (v) {
          if (v.section !== entry.target) return;
          v.inSight = entry.isIntersecting;
          if (entry.isIntersecting) started(v);
        });
      });
    });
    views.forEach(function (v) { observer.observe(v.section); });
  }

  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", main);
  else main();
})();
