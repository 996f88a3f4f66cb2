// The live tour page: each step's three ways of lighting drawn in the browser, as `oim shot --mode all`
// draws them: per-vertex (vertex_lit.glsl), OIM (the passes blended ONE, ONE with FUNC_ADD or
// FUNC_REVERSE_SUBTRACT into an 8-bit framebuffer, or a float one clamped once at the end, as
// OimMode draws them) and the per-pixel float reference (reference.glsl), with the error of OIM and
// per-vertex against the float reference (max, RMSE, p99 in 8-bit LSB) and a heatmap. The historical
// ways' step also draws the accumulation buffer (renderAccum), and multitexture and DOT3 (ways.js).
//
// One WebGL2 context draws every step (a browser keeps about 16; the page has 23 steps): it draws
// into its own canvas, off the page, and each step's canvases are 2D ones the pixels are copied
// into, so a picture stays when the context is busy with another step or lost. A lost context
// (webglcontextlost) is waited out and every drawn step drawn again when it is restored.
//
// Everything comes from steps.js and model-K.js, written by `oim tour`: the plan, the matrices,
// the pass colours, the shaders' text. Only a moved light or a changed setting is planned here (plan.js).
// URL: ?step=N&light=X,Y,Z&passes=K&probe=X,Y&present=1 (&dump=1 writes <pre id="oim-state">,
// <pre id="oim-canvas">, <pre id="oim-canvas-vertex"> and <pre id="oim-canvas-reference">, again after every redraw).
// Keys: arrows move the light of the focused canvas, [ and ] step the passes; n / p (PageDown /
// PageUp) step the tour; f presents one step full screen (arrows, space step it there), Esc leaves.
(function () {
  "use strict";
  var LIVE = window.OIM_LIVE, P = window.OimPlan, G = window.OimGl, S = window.OimSpecular, W = window.OimWays;  // S: specular.js, W: ways.js
  var params = new URLSearchParams(window.location.search);
  var PROBE_CROSS = "#ffd640";
  var LSB = 1 / 255;
  var KEY_STEP_DEG = 5;  // one arrow key press turns the light by this much
  var PAGE_PRECISION = {"8bit": "8bit", "16f": "16f", "32f": "16f"};  // live_page.PAGE_PRECISION: shot's plan of a page's target

  function element(tag, className, text) {
    var e = document.createElement(tag);
    if (className) e.className = className;
    if (text !== undefined) e.textContent = text;
    return e;
  }

  // --- the page's one WebGL2 context ------------------------------------------------------------
  function Renderer() {
    var self = this;
    this.canvas = document.createElement("canvas");
    this.canvas.width = this.canvas.height = 1;
    this.restoredListeners = [];
    this.canvas.addEventListener("webglcontextlost", function (event) {
      event.preventDefault();  // tells the browser the page wants it back (webglcontextrestored)
      self.ready = false;
    });
    this.canvas.addEventListener("webglcontextrestored", function () {
      self.setUp();
      self.restoredListeners.forEach(function (listen) { listen(); });
    });
    this.gl = this.canvas.getContext("webgl2", {antialias: false, alpha: false, depth: true, premultipliedAlpha: false,
                                                 preserveDrawingBuffer: true});
    if (this.gl) this.setUp();
  }

  Renderer.prototype.setUp = function () {
    var gl = this.gl, programs = {};
    Object.keys(LIVE.programs).forEach(function (name) { programs[name] = G.compile(gl, LIVE.programs[name]); });
    this.programs = programs;
    this.models = {};  // model id: buffers and vertex arrays
    this.mapSets = {};  // model id and map size: the six map textures
    this.targets = {};  // format and size: a framebuffer
    this.white = G.mapTexture(gl, 1, new Uint8Array([255]));
    this.floats = !!gl.getExtension("EXT_color_buffer_float");
    this.floatBlend = !!gl.getExtension("EXT_float_blend");  // the accumulation buffer adds into RGBA32F
    this.ready = true;
  };

  // The mesh of a model, one vertex array a program (their attribute locations differ).
  Renderer.prototype.model = function (id, arrays) {
    if (this.models[id]) return this.models[id];
    var gl = this.gl, corners = G.triangleCorners(arrays), buffers = {}, info = LIVE.models[id], out = {vertexCount: arrays.indices.length, arrays: {}};
    Object.keys(corners).forEach(function (name) {
      buffers[name] = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, buffers[name]);
      gl.bufferData(gl.ARRAY_BUFFER, corners[name].data, gl.STATIC_DRAW);
    });
    var programs = this.programs;
    ["oim_pass", "vertex_lit", "reference"].concat(W.PROGRAMS).forEach(function (program) {
      var vao = out.arrays[program] = gl.createVertexArray();
      gl.bindVertexArray(vao);
      Object.keys(corners).forEach(function (name) {
        var location = gl.getAttribLocation(programs[program], name);
        if (location < 0) return;
        gl.bindBuffer(gl.ARRAY_BUFFER, buffers[name]);
        gl.enableVertexAttribArray(location);
        gl.vertexAttribPointer(location, corners[name].size, gl.FLOAT, false, 0, 0);
      });
    });
    var base = out.baseColour = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, base);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGB8, info.base_colour.width, info.base_colour.height, 0, gl.RGB, gl.UNSIGNED_BYTE, arrays.baseColour);
    gl.generateMipmap(gl.TEXTURE_2D);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR_MIPMAP_LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
    return (this.models[id] = out);
  };

  Renderer.prototype.maps = function (id, size, arrays) {
    var key = id + "@" + size, gl = this.gl;
    if (!this.mapSets[key]) this.mapSets[key] = arrays.maps[size].map(function (bytes) { return G.mapTexture(gl, size, bytes); });
    return this.mapSets[key];
  };

  Renderer.prototype.target = function (name, format, width, height) {
    var key = [name, format, width, height].join(" ");
    if (!(key in this.targets)) this.targets[key] = G.renderTarget(this.gl, format, width, height);
    return this.targets[key];
  };

  Renderer.prototype.resize = function (width, height) {
    if (this.canvas.width !== width || this.canvas.height !== height) { this.canvas.width = width; this.canvas.height = height; }
  };

  // --- one step's live canvases -----------------------------------------------------------------
  function StepView(section, step, renderer) {
    this.step = step;
    this.section = section;
    this.renderer = renderer;
    // step.order and step.ambient_first are live: course.js's controls (beside the sentences) change them too.
    this.original = {order: step.order, ambientFirst: step.ambient_first};
    this.settings = {order: step.order, precision: step.target, intensity: this.stepIntensity(), filtering: step.filtering, ambient: step.ambient.slice(),
                     way: this.stepWay()};
    this.lights = step.lights.map(function (l) { return [l[0].slice(), l[1].slice()]; });  // world space, times the intensity
    this.moved = false;  // the light or a setting changed: plan.js plans it
    this.shown = step.shown;
    this.probe = null;
    this.heat = step.panes.indexOf("heatmap-vertex") >= 0 ? "vertex" : step.panes.indexOf("heatmap") >= 0 ? "oim" : "oim";
    this.build();
  }

  // The way the step's pictures reach the framebuffer, where the page draws it: blend, accum, or one of ways.js.
  StepView.prototype.stepWay = function () {
    var step = this.step;
    return step.strategy === "accum" || (step.ways && W.handles(step.strategy)) ? step.strategy : "blend";
  };

  // The intensity: the first light's colour over the colour it was given (the step's, or now).
  StepView.prototype.stepIntensity = function (lights) {
    var given = this.step.light_colours[0], lit = (lights || this.step.lights)[0][1];
    var channel = given[0] ? 0 : given[1] ? 1 : 2;
    return given[channel] ? lit[channel] / given[channel] : 1;
  };

  StepView.prototype.build = function () {
    var step = this.step, self = this, n = step.number;
    var box = this.box = this.section;
    box.hidden = false;
    box.innerHTML = "";
    var sizeNote = step.map_size === step.step_map_size ? "maps " + step.map_size + " x " + step.map_size + " as the step's pictures" :
      "maps " + step.map_size + " x " + step.map_size + " (the step's pictures use " + step.step_map_size + " x " + step.step_map_size +
      ": the page keeps its maps at most " + LIVE.constants.LIVE_MAP_SIZE + " a side)";
    box.appendChild(element("p", "live-title", "Live, in your browser (WebGL2): per-vertex, OIM and the per-pixel reference, " +
      step.size[0] + " x " + step.size[1] + ", " + sizeNote + ". Drag the OIM picture or press the arrow keys on it to move the light " +
      "(past the rim: behind), click a pixel to probe it, [ and ] step the passes."));
    this.controls = element("div", "live-controls");
    box.appendChild(this.controls);
    this.buildSettings();
    var panes = element("div", "live-panes");
    var stage = element("div", "live-stage");
    this.canvas = element("canvas");
    this.overlay = element("canvas", "live-overlay");
    [this.canvas, this.overlay].forEach(function (c) { c.width = step.size[0]; c.height = step.size[1]; stage.appendChild(c); });
    this.canvas.setAttribute("role", "img");
    this.canvas.setAttribute("aria-label", "step " + n + ": the OIM passes, live");
    this.overlay.tabIndex = 0;
    this.overlay.setAttribute("role", "application");
    this.overlay.setAttribute("aria-label", "step " + n + ": the live OIM picture. Arrow keys move the light, [ and ] step the passes, " +
                              "Enter probes the centre pixel.");
    var figure = function (body, caption) {
      var f = element("figure", "live-pane");
      f.appendChild(body);
      var c = element("figcaption", "", caption);
      f.appendChild(c);
      panes.appendChild(f);
      return c;
    };
    this.captions = {oim: figure(stage, "OIM multipass")};
    this.vertexCanvas = element("canvas");
    this.referenceCanvas = element("canvas");
    this.heatCanvas = element("canvas");
    [[this.vertexCanvas, "vertex", "per-vertex (Gouraud), live"], [this.referenceCanvas, "reference", "per-pixel float reference, live"],
     [this.heatCanvas, "heat", "error heatmap, live"]].forEach(function (c) {
      c[0].width = step.size[0]; c[0].height = step.size[1];
      c[0].setAttribute("role", "img");
      c[0].setAttribute("aria-label", "step " + n + ": " + c[2]);
      self.captions[c[1]] = figure(c[0], c[2]);
    });
    this.heatFigure = this.heatCanvas.parentNode;
    box.appendChild(panes);
    this.equation = element("div", "live-equation");
    box.appendChild(this.equation);
    this.readout = element("div", "live-readout");
    box.appendChild(this.readout);
    this.probeTable = element("pre", "live-probe");
    box.appendChild(this.probeTable);
    this.bindPointer();
    this.bindKeys();
  };

  // The passes slider, the heatmap, the light's reset, and the settings the step talks about
  // (the others under "other settings").
  StepView.prototype.buildSettings = function () {
    var self = this, step = this.step, row = this.controls;
    var label = function (text, control, into) {
      var l = element("label", "", text + " ");
      l.appendChild(control);
      (into || row).appendChild(l);
      return control;
    };
    this.slider = element("input");
    this.slider.type = "range";
    this.slider.min = 0;
    this.sliderLabel = element("span");
    var passes = element("label");
    passes.appendChild(this.sliderLabel);
    passes.appendChild(this.slider);
    row.appendChild(passes);
    this.slider.oninput = function () {
      self.shown = Number(self.slider.value) >= self.drawnTotal ? null : Number(self.slider.value);
      self.draw();
    };
    var heat = this.heatSelect = select([["oim", "OIM's error"], ["vertex", "per-vertex's error"], ["off", "off"]], this.heat);
    heat.onchange = function () { self.heat = heat.value; self.draw(); };
    label("heatmap (white at " + step.heat_scale + " LSB)", heat);
    var reset = element("button", "", "the step's light and settings");
    reset.type = "button";
    reset.onclick = function () { self.resetToStep(); };
    row.appendChild(reset);
    var settings = element("div", "live-settings");
    var others = element("details", "live-other");
    others.appendChild(element("summary", "", "other settings"));
    // A control course.js shows beside the sentences (controls-N) waits under "other settings" here.
    var course = document.getElementById("controls-" + step.number), courseNames = course ? (course.dataset.controls || "").split(" ") : [];
    var place = function (name) { return step.controls.indexOf(name) >= 0 && courseNames.indexOf(name) < 0 ? settings : others; };
    this.inputs = {};
    var order = this.inputs.order = select([["additive-first", "additive first"], ["subtractive-first", "naive (subtractive first)"]], this.settings.order);
    label("order", order, place("order"));
    var precision = this.inputs.precision = select([["8bit", "8bit"], ["16f", "16f"], ["32f", "32f"]], this.settings.precision);
    label("precision", precision, place("precision"));
    var intensity = this.inputs.intensity = range(0, 3, 0.05, this.settings.intensity);
    label("intensity", intensity, place("intensity"));
    var filtering = this.inputs.filtering = select([["bilinear", "bilinear"], ["nearest", "nearest"], ["mipmap", "mipmap"]], this.settings.filtering);
    label("filtering", filtering, place("filtering"));
    var ambient = this.inputs.ambient = range(0, 0.5, 0.01, Math.max.apply(null, this.settings.ambient));
    label("ambient (grey)", ambient, place("ambient"));
    if (step.ways) {  // the historical ways, as oim shot --strategy NAME draws them
      var way = this.inputs.way = select([["blend", "blending (OIM as published)"], ["accum", "accumulation buffer (glAccum)"],
                                          ["multitex2", "multitexture, 2 units a pass"], ["multitex4", "multitexture, 4 units a pass"],
                                          ["dot3", "DOT3 (RGB normal map)"]], this.settings.way);
      label("way", way, settings);
    }
    var changed = function () {
      self.settings = {order: order.value, precision: precision.value, intensity: Number(intensity.value), filtering: filtering.value,
                       ambient: [0, 1, 2].map(function () { return Number(ambient.value); }), way: self.inputs.way ? self.inputs.way.value : self.stepWay()};
      self.step.order = order.value;
      if (Number(intensity.value) !== self.stepIntensity(self.lights)) {
        self.lights.forEach(function (l, i) { l[1] = self.step.light_colours[i].map(function (c) { return c * self.settings.intensity; }); });
      }
      self.moved = true;
      self.draw();
    };
    Object.keys(this.inputs).forEach(function (name) { self.inputs[name].oninput = self.inputs[name].onchange = changed; });
    settings.appendChild(others);
    this.box.appendChild(settings);
  };

  function select(options, value) {
    var s = element("select");
    options.forEach(function (o) { var opt = element("option", "", o[1]); opt.value = o[0]; s.appendChild(opt); });
    s.value = value;
    return s;
  }

  function range(min, max, stepSize, value) {
    var r = element("input");
    r.type = "range"; r.min = min; r.max = max; r.step = stepSize; r.value = value;
    return r;
  }

  StepView.prototype.resetToStep = function () {
    var step = this.step;
    this.lights = step.lights.map(function (l) { return [l[0].slice(), l[1].slice()]; });
    step.order = this.original.order;
    step.ambient_first = this.original.ambientFirst;
    this.settings = {order: step.order, precision: step.target, intensity: this.stepIntensity(), filtering: step.filtering, ambient: step.ambient.slice(),
                     way: this.stepWay()};
    if (this.inputs.way) this.inputs.way.value = this.settings.way;
    this.inputs.order.value = step.order; this.inputs.precision.value = step.target; this.inputs.intensity.value = this.settings.intensity;
    this.inputs.filtering.value = step.filtering; this.inputs.ambient.value = Math.max.apply(null, step.ambient);
    this.moved = false;
    this.shown = step.shown;
    this.draw();
  };

  // Without a context: no frames, no controls, the static picture above and one line saying why.
  StepView.prototype.withoutWebgl = function (why) {
    this.box.innerHTML = "";
    this.box.className += " live-off";
    this.box.appendChild(element("p", "live-title", why + ": the picture above is this step as oim tour drew it."));
  };

  StepView.prototype.start = function () {
    var self = this;
    var reference = this.step.reference_model;  // high-to-low: the full mesh the reference is lit on
    return Promise.all([G.modelArrays(this.step.model), reference ? G.modelArrays(reference) : null]).then(function (all) {
      self.referenceArrays = all[1];
      self.arrays = all[0];
      self.draw();
      return true;
    }).catch(function (error) {
      self.withoutWebgl("The live canvas failed (" + error.message + ")");
      return false;
    });
  };

  StepView.prototype.precisionNow = function () {
    var wanted = this.settings.precision, plan = PAGE_PRECISION[wanted];
    return {target: wanted, clamps: plan === "8bit", quantised: plan === "8bit"};
  };

  // The plan of the current light and settings, every pass (the slider cuts it).
  StepView.prototype.fullPlan = function () {
    var step = this.step;
    if (!this.moved) {
      return step.plan.map(function (s) {
        return {map: s.map, colour: s.colour, gpu: s.gpu_colour, blend: s.blend, light: s.light, skipped: s.skipped, reason: s.reason,
                lightColour: s.light_colour};
      });
    }
    var lights = this.objectLights(), precision = this.precisionNow(), settings = this.settings;
    var plan = P.planLights(lights, step.material, {order: step.order, mapMax: step.skip ? step.map_max : null, ambient: settings.ambient,
                                                    targetClamps: precision.clamps, quantisedColour: precision.quantised,
                                                    colourTexture: step.colour_texture, ambientFirst: step.ambient_first,
                                                    specular: step.specular && Object.assign({lights_world: this.lights.map(function (l) { return l[0]; }),
                                                                                              world_to_object: step.world_to_object}, step.specular)});
    return plan.map(function (s) { s.gpu = P.gpuColour(s, precision.quantised); return s; });
  };

  StepView.prototype.objectLights = function () {
    var step = this.step;
    if (!this.moved) return step.lights_object.map(function (d, i) { return [d, step.lights[i][1]]; });
    return this.lights.map(function (l) { return [P.lightToObject(l[0], step.world_to_object), l[1]]; });
  };

  // Everything one drawing needs from the shared context: the mesh, the maps, the targets.
  StepView.prototype.bind = function () {
    var R = this.renderer, step = this.step, w = step.size[0], h = step.size[1];
    R.resize(w, h);
    this.gl = R.gl;
    this.mesh = R.model(step.model, this.arrays);
    this.referenceMesh = step.reference_model ? R.model(step.reference_model, this.referenceArrays) : this.mesh;
    this.maps = R.maps(step.model, step.map_size, this.arrays);
    var chosen = G.targetFormat(R.gl, this.settings.precision);
    this.formatNote = chosen.note;
    this.accumulation = R.target("sum", chosen.format, w, h);
    this.lightTarget = R.target("light", chosen.format, w, h);
    this.squareCopy = step.specular ? R.target("square copy", chosen.format, w, h) : null;  // specular.js: a squaring pass reads it
    var referenceFormat = R.floats ? "32f" : "8bit";
    this.referenceNote = R.floats ? "" : "this browser cannot render to a float target: the reference is drawn at 8 bits, its error measured against that";
    this.referenceTarget = R.target("reference", referenceFormat, w, h);
    if (!this.accumulation || !this.referenceTarget) throw new Error("no " + chosen.format + " framebuffer");
  };

  // OimMode.render: one light's passes straight into the target, several lights each apart and
  // added clamped at 0, then the ambient; a float target resolved (clamped) into the canvas.
  StepView.prototype.render = function (plan) {
    var parts = P.lightGroups(plan);
    if (this.settings.way === "accum" && parts.groups.length <= 1 && !parts.tail.length) return this.renderAccum(plan);
    if (parts.groups.length <= 1) {
      this.drawLight(plan.filter(function (s) { return !s.skipped; }), this.accumulation);
    } else {
      this.clear(this.accumulation);
      this.layDepth(this.accumulation);
      for (var i = 0; i < parts.groups.length; i++) {
        this.drawLight(parts.groups[i], this.lightTarget);
        this.resolve(this.lightTarget, this.accumulation, 65504.0, true);  // the largest half float: no ceiling
      }
      if (parts.tail.length) this.drawPasses(parts.tail, this.accumulation, false);
    }
    this.resolve(this.accumulation, null, 1.0, false);
  };

  // One target's steps into it, cleared: passes blended, or as the way of ways.js draws them.
  StepView.prototype.drawLight = function (steps, target) {
    if (W.handles(this.settings.way)) W.draw(this, this.settings.way, steps, target);
    else this.drawPasses(steps, target, true);
  };

  // The accum strategy (strategies.accumulated, strategy_draws._draw_accumulate): each term drawn into
  // the cleared colour buffer at colour / w (w its largest channel), glAccum(GL_ACCUM, +-w) adding it in
  // whole steps of 1 / ACCUM_ONE to a float target that holds them exactly, the scale-ups GL_RETURN's
  // gain; GL_RETURN clamps once, so the order of the terms does not matter.
  StepView.prototype.renderAccum = function (plan) {
    var gl = this.gl, R = this.renderer, w = this.step.size[0], h = this.step.size[1], quantised = this.precisionNow().quantised;
    var accumulation = R.target("accumulation buffer", "32f", w, h), buffer = this.accumulation, gain = 1;
    this.clear(accumulation);
    var self = this;
    plan.filter(function (s) { return !s.skipped; }).forEach(function (s) {
      if (s.blend === P.SCALE_UP) { gain *= 1 + s.colour[0]; return; }
      var weight = Math.max.apply(null, s.colour), colour = s.colour.map(function (c) { return weight > 0 ? c / weight : 0; });
      self.drawPasses([Object.assign({}, s, {blend: P.ADD, colourOverride: quantised ? colour.map(P.colour8bit) : colour})], buffer, true);
      self.fullScreen("accumulate", buffer, accumulation, true, function (program) {
        gl.uniform1f(gl.getUniformLocation(program, "accumulate_value"), (s.blend === P.SUB ? -1 : 1) * weight);
      });
    });
    this.fullScreen("accum_return", accumulation, null, false, function (program) {
      gl.uniform1f(gl.getUniformLocation(program, "return_gain"), gain);
      gl.uniform1f(gl.getUniformLocation(program, "ceiling"), 1.0);
    });
  };

  // A full-screen program reading `source` at its pixel, into `into` (null: the canvas), added or replacing.
  StepView.prototype.fullScreen = function (name, source, into, add, uniforms) {
    var gl = this.gl, program = this.renderer.programs[name];
    gl.bindFramebuffer(gl.FRAMEBUFFER, into ? into.framebuffer : null);
    gl.viewport(0, 0, this.step.size[0], this.step.size[1]);
    gl.disable(gl.DEPTH_TEST);
    if (add) { gl.enable(gl.BLEND); gl.blendFunc(gl.ONE, gl.ONE); gl.blendEquation(gl.FUNC_ADD); } else gl.disable(gl.BLEND);
    gl.useProgram(program);
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_2D, source.texture);
    gl.uniform1i(gl.getUniformLocation(program, "source"), 0);
    uniforms(program);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
  };

  StepView.prototype.clear = function (target) {
    var gl = this.gl;
    gl.bindFramebuffer(gl.FRAMEBUFFER, target ? target.framebuffer : null);
    gl.viewport(0, 0, this.step.size[0], this.step.size[1]);
    gl.depthMask(true);
    gl.clearColor(0, 0, 0, target ? 0 : 1);
    gl.clearDepth(1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
  };

  StepView.prototype.usePassProgram = function () {
    var gl = this.gl, program = this.renderer.programs.oim_pass;
    gl.useProgram(program);
    gl.bindVertexArray(this.mesh.arrays.oim_pass);
    gl.uniformMatrix4fv(gl.getUniformLocation(program, "model_view_projection"), false, this.step.model_view_projection);
    gl.uniform1i(gl.getUniformLocation(program, "illumination_map"), 0);
    gl.uniform1i(gl.getUniformLocation(program, "partner_map"), 1);
    gl.uniform1i(gl.getUniformLocation(program, "two_sided"), this.step.two_sided ? 1 : 0);
    gl.uniform2f(gl.getUniformLocation(program, "viewport_size"), this.step.size[0], this.step.size[1]);
    return program;
  };

  // A pass's map (and, for two-sided lighting, its partner) on units 0 and 1, filtered as the step says.
  StepView.prototype.bindMap = function (map) {
    var gl = this.gl, R = this.renderer, filtering = this.settings.filtering, level = this.step.max_mip_level;
    gl.activeTexture(gl.TEXTURE1);
    G.useMap(gl, map === null ? R.white : this.maps[map ^ 1], filtering, level);
    gl.activeTexture(gl.TEXTURE0);
    G.useMap(gl, map === null ? R.white : this.maps[map], filtering, level);
  };

  // Depth only: the mesh drawn adding black.
  StepView.prototype.layDepth = function (target) {
    var gl = this.gl;
    gl.bindFramebuffer(gl.FRAMEBUFFER, target.framebuffer);
    gl.enable(gl.DEPTH_TEST);
    gl.enable(gl.BLEND);
    gl.depthFunc(gl.LESS);
    gl.depthMask(true);
    gl.blendFunc(gl.ONE, gl.ONE);
    gl.blendEquation(gl.FUNC_ADD);
    var program = this.usePassProgram();
    gl.uniform3f(gl.getUniformLocation(program, "pass_colour"), 0, 0, 0);
    gl.uniform1i(gl.getUniformLocation(program, "use_texture_uv"), 0);
    gl.uniform1i(gl.getUniformLocation(program, "fixed_point_filter"), 0);
    this.bindMap(null);
    gl.drawArrays(gl.TRIANGLES, 0, this.mesh.vertexCount);
  };

  // OimMode.draw_passes: the first additive pass lays depth with LESS and blending off, the
  // others blend with LEQUAL and no depth writes; a first subtractive pass needs depth laid first.
  StepView.prototype.drawPasses = function (passes, target, clear) {
    var gl = this.gl;
    if (clear) this.clear(target);
    else gl.bindFramebuffer(gl.FRAMEBUFFER, target.framebuffer);
    gl.viewport(0, 0, this.step.size[0], this.step.size[1]);
    gl.enable(gl.DEPTH_TEST);
    gl.enable(gl.BLEND);
    if (clear && passes.length && passes[0].blend !== P.ADD) this.layDepth(target);
    var program = this.usePassProgram();
    var factors = {};
    factors[P.SCALE_UP] = [gl.DST_COLOR, gl.ONE];  // framebuffer * fragment + framebuffer
    factors[P.MODULATE] = [gl.DST_COLOR, gl.ZERO];  // framebuffer * fragment
    factors[S.SQUARE] = factors[S.TINT] = [gl.DST_COLOR, gl.ZERO];  // framebuffer * its copy, framebuffer * Cl Cs
    var equations = {};
    equations[P.SUB] = gl.FUNC_REVERSE_SUBTRACT;
    equations[P.CLAMP] = gl.MAX;
    var fixedPoint = this.settings.filtering === "bilinear";  // fixed_point_filter.glsl: as oim shot filters
    for (var i = 0; i < passes.length; i++) {
      var s = passes[i];
      var laysDepth = clear && i === 0 && s.blend === P.ADD;
      gl.depthFunc(laysDepth ? gl.LESS : gl.LEQUAL);
      gl.depthMask(laysDepth);
      if (laysDepth) {
        gl.disable(gl.BLEND);
      } else {
        gl.enable(gl.BLEND);
        var f = factors[s.blend] || [gl.ONE, gl.ONE];
        gl.blendFunc(f[0], f[1]);
        gl.blendEquation(equations[s.blend] || gl.FUNC_ADD);
      }
      gl.uniform3fv(gl.getUniformLocation(program, "pass_colour"), s.colourOverride || s.gpu);
      if (s.blend === P.MODULATE) {
        gl.activeTexture(gl.TEXTURE0);
        gl.bindTexture(gl.TEXTURE_2D, this.mesh.baseColour);
      } else if (s.blend === S.SQUARE) {  // the target's copy, read at the fragment's own pixel
        var copy = S.copyForSquare(gl, target, this.squareCopy, this.step.size[0], this.step.size[1]);
        gl.activeTexture(gl.TEXTURE0);
        gl.bindTexture(gl.TEXTURE_2D, copy);
      } else {
        this.bindMap(s.map);
      }
      gl.uniform1i(gl.getUniformLocation(program, "read_target_copy"), s.blend === S.SQUARE ? 1 : 0);
      gl.uniform1i(gl.getUniformLocation(program, "use_texture_uv"), s.blend === P.MODULATE ? 1 : 0);
      gl.uniform1i(gl.getUniformLocation(program, "fixed_point_filter"), fixedPoint && s.map !== null ? 1 : 0);
      gl.drawArrays(gl.TRIANGLES, 0, this.mesh.vertexCount);
    }
    gl.uniform1i(gl.getUniformLocation(program, "read_target_copy"), 0);
    gl.depthMask(true);
    gl.blendFunc(gl.ONE, gl.ONE);
    gl.blendEquation(gl.FUNC_ADD);
  };

  // resolve.glsl: clamp(source, 0, ceiling) into `into` (null: the context's canvas), added or replacing.
  StepView.prototype.resolve = function (source, into, ceiling, add) {
    var gl = this.gl, program = this.renderer.programs.resolve;
    gl.bindFramebuffer(gl.FRAMEBUFFER, into ? into.framebuffer : null);
    gl.viewport(0, 0, this.step.size[0], this.step.size[1]);
    gl.disable(gl.DEPTH_TEST);
    if (add) {
      gl.enable(gl.BLEND);
      gl.blendFunc(gl.ONE, gl.ONE);
      gl.blendEquation(gl.FUNC_ADD);
    } else {
      gl.disable(gl.BLEND);
      gl.clearColor(0, 0, 0, 1);
      gl.clear(gl.COLOR_BUFFER_BIT);
    }
    gl.useProgram(program);
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_2D, source.texture);
    gl.uniform1i(gl.getUniformLocation(program, "source"), 0);
    gl.uniform1f(gl.getUniformLocation(program, "ceiling"), ceiling);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
  };

  // _LitMode.draw: one pass of vertex_lit.glsl or reference.glsl, depth LESS, nothing blended.
  StepView.prototype.drawLit = function (name, target, mesh) {
    var gl = this.gl, program = this.renderer.programs[name], step = this.step;
    mesh = mesh || this.mesh;
    this.clear(target);
    gl.enable(gl.DEPTH_TEST);
    gl.disable(gl.BLEND);
    gl.depthFunc(gl.LESS);
    gl.useProgram(program);
    gl.bindVertexArray(mesh.arrays[name]);
    var lights = this.objectLights(), max = LIVE.constants.MAX_LIGHTS, directions = new Float32Array(3 * max), colours = new Float32Array(3 * max);
    lights.forEach(function (l, i) { directions.set(l[0], 3 * i); colours.set(l[1], 3 * i); });
    var u = function (n) { return gl.getUniformLocation(program, n); };
    gl.uniformMatrix4fv(u("model_view_projection"), false, step.model_view_projection);
    gl.uniform3fv(u("light_directions"), directions);
    gl.uniform3fv(u("light_colours"), colours);
    gl.uniform1i(u("light_count"), lights.length);
    gl.uniform3fv(u("material_colour"), step.material);
    gl.uniform3fv(u("ambient_colour"), this.settings.ambient);
    gl.uniform1i(u("use_base_colour"), step.colour_texture ? 1 : 0);
    gl.uniform1i(u("base_colour"), 7);
    gl.uniform1i(u("clamp_before_base_colour"), 0);
    gl.uniform1i(u("two_sided"), step.two_sided ? 1 : 0);
    gl.activeTexture(gl.TEXTURE7);
    gl.bindTexture(gl.TEXTURE_2D, this.mesh.baseColour);
    gl.activeTexture(gl.TEXTURE0);
    gl.drawArrays(gl.TRIANGLES, 0, mesh.vertexCount);
  };

  // The bound framebuffer's pixels, bottom row first, as 8-bit or float.
  StepView.prototype.readPixels = function (float) {
    var gl = this.gl, w = this.step.size[0], h = this.step.size[1];
    var pixels = float ? new Float32Array(4 * w * h) : new Uint8Array(4 * w * h);
    gl.readPixels(0, 0, w, h, gl.RGBA, float ? gl.FLOAT : gl.UNSIGNED_BYTE, pixels);
    return pixels;
  };

  // 8-bit pixels (bottom row first) into a 2D canvas, top row first.
  function paint(canvas, pixels, width, height) {
    var c = canvas.getContext("2d"), image = c.createImageData(width, height), row = 4 * width;
    for (var y = 0; y < height; y++) image.data.set(pixels.subarray((height - 1 - y) * row, (height - y) * row), y * row);
    for (var i = 3; i < image.data.length; i += 4) image.data[i] = 255;
    c.putImageData(image, 0, 0);
  }

  // oim.core.metrics.measure_images: over the covered pixels, each channel's |image - reference|
  // in LSB against the float reference clamped to [0, 1]; max and p99 of each pixel's worst channel,
  // RMSE over every channel; `worst` (per pixel, -1 where not covered) paints the heatmap.
  function measure(image, reference, covered) {
    var n = covered.length, worst = new Float32Array(n).fill(-1), squares = 0, count = 0, values = [];
    for (var p = 0; p < n; p++) {
      if (!covered[p]) continue;
      var w = 0;
      for (var c = 0; c < 3; c++) {
        var r = Math.min(Math.max(reference[4 * p + c], 0), 1);
        var e = Math.abs(Math.fround(image[4 * p + c] / 255) - r) / LSB;
        squares += e * e;
        if (e > w) w = e;
      }
      count += 3;
      worst[p] = w;
      values.push(w);
    }
    if (!count) return {max_lsb: 0, rmse_lsb: 0, p99_lsb: 0, covered: 0, worst: worst};
    var sorted = Float64Array.from(values).sort(), at = 0.99 * (sorted.length - 1), low = Math.floor(at);
    var p99 = sorted[low] + (sorted[Math.min(low + 1, sorted.length - 1)] - sorted[low]) * (at - low);  // numpy's linear percentile
    return {max_lsb: sorted[sorted.length - 1], rmse_lsb: Math.sqrt(squares / count), p99_lsb: p99, covered: count / 3, worst: worst};
  }

  // oim.core.metrics.error_heatmap: the ramp from black (exact) to white at the step's scale, grey off the model.
  function heatPixels(worst, scale) {
    var ramp = LIVE.constants.HEAT_RAMP, grey = LIVE.constants.HEAT_BACKGROUND, out = new Uint8Array(4 * worst.length);
    for (var p = 0; p < worst.length; p++) {
      if (worst[p] < 0) { out[4 * p] = out[4 * p + 1] = out[4 * p + 2] = grey; continue; }
      var scaled = Math.min(Math.max(worst[p] / scale, 0), 1) * (ramp.length - 1), low = Math.min(Math.floor(scaled), ramp.length - 2), f = scaled - low;
      for (var c = 0; c < 3; c++) out[4 * p + c] = Math.round(ramp[low][c] * (1 - f) + ramp[low + 1][c] * f);
    }
    return out;
  }

  StepView.prototype.draw = function () {
    if (!this.arrays || !this.renderer.ready) return;
    var gl = this.renderer.gl, step = this.step, w = step.size[0], h = step.size[1];
    this.settings.order = step.order;  // course.js may have changed these
    this.settings.intensity = this.stepIntensity(this.lights);
    this.inputs.order.value = step.order;
    this.inputs.intensity.value = this.settings.intensity;
    this.bind();
    var plan = this.fullPlan();
    this.drawnTotal = plan.filter(function (s) { return !s.skipped; }).length;
    if (this.shown !== null && this.shown !== undefined && this.shown > this.drawnTotal) this.shown = null;
    var cut = P.applyShown(plan, this.shown);
    this.render(cut);
    this.current = cut;
    var oim = this.readPixels(false);
    this.drawLit("vertex_lit", null);
    var vertex = this.readPixels(false);
    var float = this.referenceTarget.format !== "8bit", drawn = null;
    if (this.referenceMesh !== this.mesh) {  // high-to-low (reference_and_mask): measured where both surfaces cover the pixel
      this.drawLit("reference", this.referenceTarget);
      drawn = this.readPixels(float);
    }
    this.drawLit("reference", this.referenceTarget, this.referenceMesh);
    var reference = this.readPixels(float);
    if (gl.isContextLost()) return;  // lost while drawing: what was read is zeros; the canvases keep their pictures
    paint(this.canvas, oim, w, h);
    paint(this.vertexCanvas, vertex, w, h);
    if (!float) reference = Float32Array.from(reference, function (v) { return v / 255; });
    var covered = new Uint8Array(w * h);
    for (var p = 0; p < w * h; p++) covered[p] = reference[4 * p + 3] > 0 && (!drawn || drawn[4 * p + 3] > 0) ? 1 : 0;
    var reference8 = new Uint8Array(4 * w * h);
    for (var i = 0; i < reference8.length; i++) reference8[i] = Math.round(Math.min(Math.max(reference[i], 0), 1) * 255);  // to_uint8
    paint(this.referenceCanvas, reference8, w, h);
    gl.finish();
    var errors = this.errors = {oim: measure(oim, reference, covered), vertex: measure(vertex, reference, covered)};
    this.heatFigure.hidden = this.heat === "off";
    if (this.heat !== "off") paint(this.heatCanvas, heatPixels(errors[this.heat].worst, step.heat_scale), w, h);
    this.slider.max = this.drawnTotal;
    this.slider.value = this.shown === null || this.shown === undefined ? this.drawnTotal : this.shown;
    this.sliderLabel.textContent = "after pass " + this.slider.value + " of " + this.drawnTotal + " ";
    this.caption();
    this.describe(cut);
    this.fillEquation(cut);
    if (this.probe) this.probeAt(this.probe[0], this.probe[1]);
    this.drawOverlay();
    if (this.dumping) this.dump();
  };

  StepView.prototype.caption = function () {
    var e = this.errors, fmt = function (m) { return "max " + m.max_lsb.toFixed(1) + "  RMSE " + m.rmse_lsb.toFixed(2) + "  p99 " + m.p99_lsb.toFixed(2) + " LSB"; };
    var partial = this.shown !== null && this.shown !== undefined && this.shown < this.drawnTotal;
    this.captions.oim.textContent = "OIM multipass: " + (partial ? "after pass " + this.shown + " (a partial sum); " : "") + fmt(e.oim);
    this.captions.vertex.textContent = "per-vertex: " + fmt(e.vertex);
    this.captions.reference.textContent = "reference: float, per pixel, " + e.oim.covered + " pixels covered";
    this.captions.heat.textContent = (this.heat === "vertex" ? "per-vertex's" : "OIM's") + " error: black 0, white >= " + this.step.heat_scale + " LSB";
    this.overlay.setAttribute("aria-label", "step " + this.step.number + ": the live OIM picture, light " + this.lights[0][0].map(function (c) { return c.toFixed(2); }).join(", ") +
                              ", " + this.slider.value + " of " + this.drawnTotal + " passes, " + fmt(e.oim) + ". Arrow keys move the light, [ and ] step the passes.");
  };

  // The step's equation with the live numbers (oim.tour.steps.equation_values, the ones the page knows).
  StepView.prototype.fillEquation = function (plan) {
    var template = this.step.equation;
    if (!template) { this.equation.hidden = true; return; }
    var values = {}, lo = this.objectLights()[0][0], e = this.errors;
    var triple = function (v) { return "(" + v.map(function (c) { return Number(c).toFixed(2); }).join(", ") + ")"; };
    var signed = function (x) { return (x >= 0 ? "+" : "") + x.toFixed(3); };
    var drawn = plan.filter(function (s) { return !s.skipped; });
    var shown = plan.filter(function (s) { return !s.skipped || s.skipped === "after the pass shown"; });
    var names = LIVE.constants.MAP_NAMES;
    values.light = triple(this.lights[0][0]); values.light_object = triple(lo);
    values.Lx = signed(lo[0]); values.Ly = signed(lo[1]); values.Lz = signed(lo[2]);
    values.passes = String(shown.length); values.skipped = String(plan.length - shown.length);
    values.shown = drawn.length + " of " + shown.length;
    values.precision = this.settings.precision; values.intensity = this.settings.intensity.toFixed(2); values.ambient = triple(this.settings.ambient);
    values.map_size = String(this.step.map_size);
    values.sum = shown.filter(function (s) { return s.map !== null && s.light === 0; }).map(function (s) {
      return (s.blend === P.SUB ? "- " : "+ ") + Math.abs(lo[s.map >> 1]).toFixed(3) + " " + names[s.map];
    }).join(" ") || "0";
    values.pass_k = drawn.length ? passSentence(drawn.length, drawn[drawn.length - 1]) : "no pass yet: the framebuffer is cleared to 0";
    values.strategy = this.settings.way;
    ["oim", "vertex"].forEach(function (mode) {
      values[mode + "_max"] = e[mode].max_lsb.toFixed(2); values[mode + "_rmse"] = e[mode].rmse_lsb.toFixed(2); values[mode + "_p99"] = e[mode].p99_lsb.toFixed(2);
    });
    values.covered = e.oim.covered.toLocaleString("en");
    var pictures = this.step.values, fromPictures = false;
    this.equation.textContent = "live: " + template.replace(/\{(\w+)\}/g, function (all, name) {
      if (name in values) return values[name];
      fromPictures = true;
      return name in pictures ? pictures[name] + "*" : "...";
    }) + (fromPictures ? "\n* not measured live: the figure of the step's pictures" : "");
  };

  // oim.tour.steps._pass_sentence: "pass k: framebuffer + colour x map".
  function passSentence(number, s) {
    var verb = {}, names = LIVE.constants.MAP_NAMES;
    verb[P.ADD] = "+"; verb[P.SUB] = "-"; verb[P.SCALE_UP] = "x (1 +"; verb[P.CLAMP] = "max(0,"; verb[P.MODULATE] = "x";
    var grey = s.colour[0] === s.colour[1] && s.colour[1] === s.colour[2];
    var colour = grey ? s.colour[0].toFixed(3) : "(" + s.colour.map(function (c) { return c.toFixed(2); }).join(", ") + ")";
    var operand = s.map !== null ? names[s.map] : s.blend === P.MODULATE ? "texel" : "1";
    var closing = s.blend === P.SCALE_UP || s.blend === P.CLAMP ? ")" : "";
    return "pass " + number + ": framebuffer " + verb[s.blend] + " " + colour + " x " + operand + closing;
  }

  StepView.prototype.describe = function (plan) {
    var names = LIVE.constants.MAP_NAMES, box = this.readout, objectLight = this.objectLights()[0][0];
    var fmt = function (v) { return "(" + v.map(function (c) { return c.toFixed(2); }).join(", ") + ")"; };
    box.innerHTML = "";
    var strategyNote = this.settings.way === "blend" && this.step.strategy !== "blend" ? this.step.strategy_note : "";  // drawn by blending
    var notes = [this.formatNote, this.referenceNote, strategyNote, this.step.reference_note].filter(Boolean);
    box.appendChild(element("p", "", "L = " + fmt(this.lights[0][0]) + " in world space, " + fmt(objectLight) + " in object space; " +
      plan.filter(function (s) { return !s.skipped; }).length + " passes drawn." + notes.map(function (n) { return " Note: " + n + "."; }).join("")));
    var list = element("ol", "live-plan");
    plan.forEach(function (s) {
      var sign = s.blend === P.ADD ? "+" : s.blend === P.SUB ? "-" : "";
      var name = s.map === null ? {"scale-up": "scale", "clamp-at-zero": "clamp", "multiply": "base colour"}[s.blend] || "ambient" : names[s.map];
      var item = element("li", s.skipped ? "skipped" : s.blend === P.SUB ? "subtract" : "add", sign + name + " " + s.gpu.map(function (c) { return c.toFixed(3); }).join(" "));
      item.title = s.reason + (s.skipped ? " (skipped: " + s.skipped + ")" : "");
      list.appendChild(item);
    });
    box.appendChild(list);
  };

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

  // The probe: the framebuffer at one pixel after each drawn pass, each prefix drawn and read back,
  // and each pass's texel (its map, filtered, at the pixel), fragment (texel x colour, as the
  // target rounds it), the sum before the target clamps and the value it keeps.
  StepView.prototype.probeAt = function (x, y) {
    var gl = this.gl, plan = this.fullPlan(), total = this.drawnTotal, rows = [];
    var float = this.accumulation.format !== "8bit", names = LIVE.constants.MAP_NAMES;
    var glY = this.step.size[1] - 1 - y;
    var drawn = plan.filter(function (s) { return !s.skipped; });
    this.probeValues = [];
    this.probeRows = [];
    rows.push("pixel (" + x + ", " + y + ")  pass        texel   colour x 255 (r g b)      fragment (r g b)       unclamped (r g b)      framebuffer (r g b)");
    var read = function (target) {
      gl.bindFramebuffer(gl.FRAMEBUFFER, target.framebuffer);
      var pixel = target.format === "8bit" ? new Uint8Array(4) : new Float32Array(4);
      gl.readPixels(x, glY, 1, 1, gl.RGBA, target.format === "8bit" ? gl.UNSIGNED_BYTE : gl.FLOAT, pixel);
      return Array.from(pixel).slice(0, 3).map(function (c) { return target.format === "8bit" ? c : c * 255; });
    };
    var before = [0, 0, 0];
    var texelTarget = this.renderer.floats ? this.renderer.target("texel", "32f", this.step.size[0], this.step.size[1]) : null;
    var cells = function (v, digits) { return v.map(function (c) { return c.toFixed(digits).padStart(7); }).join(""); };
    for (var k = 1; k <= total; k++) {
      var s = drawn[k - 1], texel = null;
      if (s.map !== null && texelTarget) {  // the map alone, colour 1, into a float target: the filtered texel
        this.drawPasses([Object.assign({}, s, {blend: P.ADD, colourOverride: [1, 1, 1]})], texelTarget, true);
        texel = read(texelTarget)[0];
      }
      this.render(P.applyShown(plan, k));
      var after = read(this.accumulation), sign = s.blend === P.SUB ? -1 : 1;
      var fragment = texel === null ? null : s.gpu.map(function (c) { var f = texel / 255 * c * 255; return float ? f : Math.round(f); });
      var unclamped = fragment === null || (s.blend !== P.ADD && s.blend !== P.SUB) ? null : before.map(function (b, i) { return b + sign * fragment[i]; });
      this.probeValues.push(after);
      this.probeRows.push({pass: k, map: s.map, blend: s.blend, texel: texel, colour: s.gpu.map(function (c) { return c * 255; }),
                           fragment: fragment, unclamped: unclamped, after: after});
      var label = (s.blend === P.ADD ? "+" : s.blend === P.SUB ? "-" : s.blend + " ") + (s.map === null ? "" : names[s.map]);
      rows.push(("  " + k + ".").padEnd(20) + label.padEnd(10) + (texel === null ? "      -" : texel.toFixed(1).padStart(7)) + "  " +
                cells(s.gpu.map(function (c) { return c * 255; }), 1) + "   " + (fragment ? cells(fragment, float ? 2 : 0) : "      -".repeat(3)) + "   " +
                (unclamped ? cells(unclamped, float ? 2 : 0) : "      -".repeat(3)) + "   " + cells(after, float ? 2 : 0));
      before = after;
    }
    if (!total) rows.push("  no pass is drawn: the framebuffer stays black");
    this.probeTable.textContent = rows.join("\n") + "\n(texel: the map at the pixel x 255, filtered; fragment: texel x colour" +
      (float ? "" : ", rounded to 8 bits") + "; unclamped: the framebuffer before it plus or minus the fragment; framebuffer: what the target kept" +
      (float ? ", clamped once at the end" : ", clamped to 0-255 at every pass") + ")";
    this.render(this.current);
  };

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

  // --- the page: steps, keys, the counter, presenter mode ------------------------------------------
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

  function main() {
    if (!LIVE || !P || !G) return;
    var wanted = Number(params.get("step")) || null, dump = params.get("dump") === "1";
    var boxes = LIVE.steps.map(function (step) { return [document.getElementById("live-" + step.number), step]; }).filter(function (b) { return b[0]; });
    var renderer = window.WebGL2RenderingContext ? new Renderer() : null;
    LIVE.renderer = renderer;
    var views = boxes.map(function (b) { return new StepView(b[0], b[1], renderer); });
    LIVE.views = views;  // for a test page's script, and for a curious student's console
    var tour = LIVE.tour = new Tour(views);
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
