// The live tour page: each step's OIM passes drawn with WebGL2 blending, as the GL back end draws
// them (app/oim/gl/modes.py, OimMode): the mesh once per map, textured with it and coloured |Li| Cl Cd,
// blended ONE, ONE with FUNC_ADD or FUNC_REVERSE_SUBTRACT into an 8-bit framebuffer (the float
// steps into a float one, clamped once at the end). Drag on the picture to move the light, move
// the "after pass k" slider, click a pixel for its probe table.
//
// Everything comes from steps.js and model-K.js, written by `oim tour`: the plan, the matrices,
// the pass colours, the shaders' text. Only a moved light is planned here (plan.js).
// URL: ?step=N&light=X,Y,Z&passes=K&probe=X,Y (&dump=1 writes <pre id="oim-state"> and <pre id="oim-canvas">).
(function () {
  "use strict";
  var LIVE = window.OIM_LIVE, P = window.OimPlan, S = window.OimSpecular;  // steps.js and model-K.js; plan.js; specular.js
  var params = new URLSearchParams(window.location.search);
  var PROBE_CROSS = "#ffd640";

  var G = window.OimGl, modelArrays = G.modelArrays, triangleCorners = G.triangleCorners, compile = G.compile;
  var mapTexture = G.mapTexture, renderTarget = G.renderTarget, targetFormat = G.targetFormat;

  // --- one step's live canvas -----------------------------------------------------------------
  function StepView(section, step) {
    this.step = step;
    this.section = section;
    this.lights = step.lights.map(function (l) { return [l[0].slice(), l[1].slice()]; });  // world space, times the intensity
    this.moved = false;
    this.shown = step.shown;
    this.probe = null;
    this.fixedPointFilter = step.filtering === "bilinear";  // fixed_point_filter.glsl: as oim shot filters
    this.build();
  }

  StepView.prototype.build = function () {
    var step = this.step, self = this;
    var box = this.box = this.section;
    box.hidden = false;
    box.innerHTML = "";
    var heading = document.createElement("p");
    heading.className = "live-title";
    heading.textContent = "Live: the OIM passes of this step in your browser (WebGL2), " + step.size[0] + " x " + step.size[1] +
      ", maps " + LIVE.constants.LIVE_MAP_SIZE + " x " + LIVE.constants.LIVE_MAP_SIZE + ". Drag to move the light (past the rim: behind), click a pixel to probe it.";
    box.appendChild(heading);
    var stage = document.createElement("div");
    stage.className = "live-stage";
    this.canvas = document.createElement("canvas");
    this.overlay = document.createElement("canvas");
    [this.canvas, this.overlay].forEach(function (c) { c.width = step.size[0]; c.height = step.size[1]; stage.appendChild(c); });
    this.overlay.className = "live-overlay";
    box.appendChild(stage);
    var controls = document.createElement("div");
    controls.className = "live-controls";
    this.slider = document.createElement("input");
    this.slider.type = "range";
    this.slider.min = 0;
    this.sliderLabel = document.createElement("span");
    controls.appendChild(this.sliderLabel);
    controls.appendChild(this.slider);
    var reset = document.createElement("button");
    reset.textContent = "the step's light";
    reset.onclick = function () { self.lights = step.lights.map(function (l) { return [l[0].slice(), l[1].slice()]; }); self.moved = false; self.draw(); };
    controls.appendChild(reset);
    box.appendChild(controls);
    this.readout = document.createElement("div");
    this.readout.className = "live-readout";
    box.appendChild(this.readout);
    this.probeTable = document.createElement("pre");
    this.probeTable.className = "live-probe";
    box.appendChild(this.probeTable);
    this.slider.oninput = function () {
      var total = self.drawnTotal;
      self.shown = Number(self.slider.value) >= total ? null : Number(self.slider.value);
      self.draw();
    };
    this.bindPointer();
  };

  StepView.prototype.start = function () {
    var self = this, step = this.step;
    var gl = this.gl = this.canvas.getContext("webgl2", {antialias: false, alpha: false, depth: false, premultipliedAlpha: false,
                                                         preserveDrawingBuffer: true});
    if (!gl) {
      this.readout.textContent = "This browser gives no WebGL2 context: the picture above is the step as oim tour drew it.";
      return Promise.resolve(false);
    }
    return modelArrays(step.model).then(function (a) {
      var model = LIVE.models[step.model];
      self.passProgram = compile(gl, LIVE.programs.oim_pass);
      self.resolveProgram = compile(gl, LIVE.programs.resolve);
      self.vertexArray = gl.createVertexArray();
      gl.bindVertexArray(self.vertexArray);
      var corners = triangleCorners(a);
      Object.keys(corners).forEach(function (name) {
        var location = gl.getAttribLocation(self.passProgram, name);
        if (location < 0) return;
        var buffer = gl.createBuffer();
        gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
        gl.bufferData(gl.ARRAY_BUFFER, corners[name].data, gl.STATIC_DRAW);
        gl.enableVertexAttribArray(location);
        gl.vertexAttribPointer(location, corners[name].size, gl.FLOAT, false, 0, 0);
      });
      self.vertexCount = a.indices.length;
      self.maps = a.maps.map(function (bytes) { return mapTexture(gl, model.map_size, bytes, step.filtering, step.max_mip_level); });
      self.white = mapTexture(gl, 1, new Uint8Array([255]), "nearest", 0);
      var base = self.baseColour = gl.createTexture();
      gl.bindTexture(gl.TEXTURE_2D, base);
      gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGB8, model.base_colour.width, model.base_colour.height, 0, gl.RGB, gl.UNSIGNED_BYTE, a.baseColour);
      gl.generateMipmap(gl.TEXTURE_2D);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR_MIPMAP_LINEAR);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
      var chosen = targetFormat(gl, step.target);
      self.formatNote = chosen.note;
      self.accumulation = renderTarget(gl, chosen.format, step.size[0], step.size[1]);
      self.lightTarget = renderTarget(gl, chosen.format, step.size[0], step.size[1]);
      self.squareCopy = step.specular ? renderTarget(gl, chosen.format, step.size[0], step.size[1]) : null;  // specular.js
      if (!self.accumulation) throw new Error("no " + chosen.format + " framebuffer");
      self.draw();
      return true;
    }).catch(function (error) {
      self.readout.textContent = "The live canvas failed (" + error.message + "): the picture above is the step as oim tour drew it.";
      return false;
    });
  };

  // The plan of the current light, every pass (the slider cuts it).
  StepView.prototype.fullPlan = function () {
    var step = this.step;
    if (!this.moved) {
      return step.plan.map(function (s) {
        return {map: s.map, colour: s.colour, gpu: s.gpu_colour, blend: s.blend, light: s.light, skipped: s.skipped, reason: s.reason};
      });
    }
    var lights = this.objectLights();
    var plan = P.planLights(lights, step.material, {order: step.order, mapMax: step.skip ? step.map_max : null, ambient: step.ambient,
                                                    targetClamps: step.target_clamps, quantisedColour: step.quantised_colour,
                                                    colourTexture: step.colour_texture, ambientFirst: step.ambient_first,
                                                    specular: step.specular && Object.assign({lights_world: this.lights.map(function (l) { return l[0]; }),
                                                                                              world_to_object: step.world_to_object}, step.specular)});
    return plan.map(function (s) { s.gpu = P.gpuColour(s, step.quantised_colour); return s; });
  };

  StepView.prototype.objectLights = function () {
    var step = this.step;
    if (!this.moved) return step.lights_object.map(function (d, i) { return [d, step.lights[i][1]]; });
    return this.lights.map(function (l) { return [P.lightToObject(l[0], step.world_to_object), l[1]]; });
  };

  // OimMode.render: one light's passes straight into the target, several lights each apart and
  // added clamped at 0, then the ambient; a float target resolved (clamped) into the canvas.
  StepView.prototype.render = function (plan) {
    var gl = this.gl, parts = P.lightGroups(plan);
    if (parts.groups.length <= 1) {
      this.drawPasses(plan.filter(function (s) { return !s.skipped; }), this.accumulation, true);
    } else {
      this.clear(this.accumulation);
      this.layDepth(this.accumulation);
      for (var i = 0; i < parts.groups.length; i++) {
        this.drawPasses(parts.groups[i], this.lightTarget, true);
        this.resolve(this.lightTarget, this.accumulation, 65504.0, true);  // the largest half float: no ceiling
      }
      if (parts.tail.length) this.drawPasses(parts.tail, this.accumulation, false);
    }
    this.resolve(this.accumulation, null, 1.0, false);
    gl.finish();
  };

  StepView.prototype.clear = function (target) {
    var gl = this.gl;
    gl.bindFramebuffer(gl.FRAMEBUFFER, target.framebuffer);
    gl.viewport(0, 0, this.step.size[0], this.step.size[1]);
    gl.depthMask(true);
    gl.clearColor(0, 0, 0, 0);
    gl.clearDepth(1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
  };

  StepView.prototype.usePassProgram = function () {
    var gl = this.gl, program = this.passProgram;
    gl.useProgram(program);
    gl.bindVertexArray(this.vertexArray);
    gl.uniformMatrix4fv(gl.getUniformLocation(program, "model_view_projection"), false, this.step.model_view_projection);
    gl.uniform1i(gl.getUniformLocation(program, "illumination_map"), 0);
    gl.uniform2f(gl.getUniformLocation(program, "viewport_size"), this.step.size[0], this.step.size[1]);
    gl.activeTexture(gl.TEXTURE0);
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
    this.usePassProgram();
    gl.uniform3f(gl.getUniformLocation(this.passProgram, "pass_colour"), 0, 0, 0);
    gl.uniform1i(gl.getUniformLocation(this.passProgram, "use_texture_uv"), 0);
    gl.bindTexture(gl.TEXTURE_2D, this.white);
    gl.drawArrays(gl.TRIANGLES, 0, this.vertexCount);
  };

  // OimMode.draw_passes: the first additive pass lays depth with LESS and blending off, the
  // others blend with LEQUAL and no depth writes; a first subtractive pass needs depth laid first.
  StepView.prototype.drawPasses = function (passes, target, clear) {
    var gl = this.gl, program = this.passProgram;
    if (clear) this.clear(target);
    else gl.bindFramebuffer(gl.FRAMEBUFFER, target.framebuffer);
    gl.viewport(0, 0, this.step.size[0], this.step.size[1]);
    gl.enable(gl.DEPTH_TEST);
    gl.enable(gl.BLEND);
    if (clear && passes.length && passes[0].blend !== P.ADD) this.layDepth(target);
    this.usePassProgram();
    var factors = {};
    factors[P.SCALE_UP] = [gl.DST_COLOR, gl.ONE];  // framebuffer * fragment + framebuffer
    factors[P.MODULATE] = [gl.DST_COLOR, gl.ZERO];  // framebuffer * fragment
    factors[S.SQUARE] = factors[S.TINT] = [gl.DST_COLOR, gl.ZERO];  // framebuffer * its copy, framebuffer * Cl Cs
    var equations = {};
    equations[P.SUB] = gl.FUNC_REVERSE_SUBTRACT;
    equations[P.CLAMP] = gl.MAX;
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
      gl.uniform3fv(gl.getUniformLocation(program, "pass_colour"), s.gpu);
      var texture = s.blend === P.MODULATE ? this.baseColour : s.map === null ? this.white : this.maps[s.map];
      if (s.blend === S.SQUARE) texture = S.copyForSquare(gl, target, this.squareCopy, this.step.size[0], this.step.size[1]);
      gl.uniform1i(gl.getUniformLocation(program, "read_target_copy"), s.blend === S.SQUARE ? 1 : 0);
      gl.bindTexture(gl.TEXTURE_2D, texture);
      gl.uniform1i(gl.getUniformLocation(program, "use_texture_uv"), s.blend === P.MODULATE ? 1 : 0);
      gl.uniform1i(gl.getUniformLocation(program, "fixed_point_filter"), this.fixedPointFilter && s.map !== null ? 1 : 0);
      gl.drawArrays(gl.TRIANGLES, 0, this.vertexCount);
    }
    gl.uniform1i(gl.getUniformLocation(program, "read_target_copy"), 0);
    gl.depthMask(true);
    gl.blendFunc(gl.ONE, gl.ONE);
    gl.blendEquation(gl.FUNC_ADD);
  };

  // resolve.glsl: clamp(source, 0, ceiling) into `into` (null: the canvas), added or replacing.
  StepView.prototype.resolve = function (source, into, ceiling, add) {
    var gl = this.gl, program = this.resolveProgram;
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

  StepView.prototype.draw = function () {
    if (!this.gl || !this.accumulation) return;
    var plan = this.fullPlan();
    this.drawnTotal = plan.filter(function (s) { return !s.skipped; }).length;
    if (this.shown !== null && this.shown !== undefined && this.shown > this.drawnTotal) this.shown = null;
    var cut = P.applyShown(plan, this.shown);
    this.render(cut);
    this.current = cut;
    this.slider.max = this.drawnTotal;
    this.slider.value = this.shown === null || this.shown === undefined ? this.drawnTotal : this.shown;
    this.sliderLabel.textContent = "after pass " + this.slider.value + " of " + this.drawnTotal;
    this.describe(cut);
    if (this.probe) this.probeAt(this.probe[0], this.probe[1]);
    this.drawOverlay();
  };

  StepView.prototype.describe = function (plan) {
    var names = LIVE.constants.MAP_NAMES, box = this.readout, objectLight = this.objectLights()[0][0];
    var fmt = function (v) { return "(" + v.map(function (c) { return c.toFixed(2); }).join(", ") + ")"; };
    box.innerHTML = "";
    var line = document.createElement("p");
    line.textContent = "L = " + fmt(this.lights[0][0]) + " in world space, " + fmt(objectLight) + " in object space; " +
      plan.filter(function (s) { return !s.skipped; }).length + " passes drawn." + (this.formatNote ? " Note: " + this.formatNote + "." : "") +
      (this.step.strategy_note ? " Note: " + this.step.strategy_note + "." : "");
    box.appendChild(line);
    var list = document.createElement("ol");
    list.className = "live-plan";
    plan.forEach(function (s) {
      var item = document.createElement("li");
      var sign = s.blend === P.ADD ? "+" : s.blend === P.SUB ? "-" : "";
      var name = s.map === null ? {"scale-up": "scale", "clamp-at-zero": "clamp", "multiply": "base colour"}[s.blend] || "ambient" : names[s.map];
      item.textContent = sign + name + " " + s.gpu.map(function (c) { return c.toFixed(3); }).join(" ");
      item.title = s.reason + (s.skipped ? " (skipped: " + s.skipped + ")" : "");
      item.className = s.skipped ? "skipped" : s.blend === P.SUB ? "subtract" : "add";
      list.appendChild(item);
    });
    box.appendChild(list);
  };

  // Light and probe marks on a 2D canvas above the WebGL one, which stays the picture itself.
  StepView.prototype.drawOverlay = function () {
    var c = this.overlay.getContext("2d"), w = this.overlay.width, h = this.overlay.height;
    c.clearRect(0, 0, w, h);
    var v = this.step.view, l = this.lights[0][0];
    var eye = [0, 1, 2].map(function (row) { return v[row] * l[0] + v[4 + row] * l[1] + v[8 + row] * l[2]; });
    var n = Math.hypot(eye[0], eye[1], eye[2]) || 1;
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
      [[3, 0], [-8, 0], [0, 3], [0, -8]].forEach(function (o) { c.fillRect(p[0] + o[0] + (o[0] ? 0 : 0), p[1] + o[1], o[0] ? 6 : 1, o[1] ? 6 : 1); });
    }
  };

  // Pointer position to a light direction: the disc of the canvas is the hemisphere towards the
  // viewer; the ring past its rim (out to twice the radius) the hemisphere behind.
  StepView.prototype.lightFromPointer = function (event) {
    var rect = this.canvas.getBoundingClientRect();
    var x = (event.clientX - rect.left) / rect.width * 2 - 1, y = 1 - (event.clientY - rect.top) / rect.height * 2;
    var r = Math.min(Math.hypot(x, y), 2), eye;
    if (r <= 1) eye = [x, y, Math.sqrt(1 - r * r)];
    else { var s = (2 - r) / r; eye = [x * s, y * s, -Math.sqrt(Math.max(0, 1 - (2 - r) * (2 - r)))]; }
    var v = this.step.view;  // world to eye; its transpose takes eye to world
    return [0, 1, 2].map(function (col) { return v[4 * col] * eye[0] + v[4 * col + 1] * eye[1] + v[4 * col + 2] * eye[2]; });
  };

  StepView.prototype.bindPointer = function () {
    var self = this, down = null;
    this.overlay.addEventListener("pointerdown", function (e) { down = [e.clientX, e.clientY, false]; self.overlay.setPointerCapture(e.pointerId); });
    this.overlay.addEventListener("pointermove", function (e) {
      if (!down) return;
      if (Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 3) down[2] = true;
      if (down[2]) { self.lights[0][0] = self.lightFromPointer(e); self.moved = true; self.draw(); }
    });
    this.overlay.addEventListener("pointerup", function (e) {
      if (down && !down[2]) {
        var rect = self.canvas.getBoundingClientRect();
        self.probe = [Math.floor((e.clientX - rect.left) / rect.width * self.step.size[0]), Math.floor((e.clientY - rect.top) / rect.height * self.step.size[1])];
        self.draw();
      }
      down = null;
    });
  };

  // The probe: the framebuffer at one pixel after each drawn pass, each prefix drawn and read back.
  StepView.prototype.probeAt = function (x, y) {
    var gl = this.gl, plan = this.fullPlan(), total = this.drawnTotal, rows = [];
    var float = this.accumulation.format !== "8bit", names = LIVE.constants.MAP_NAMES;
    var glY = this.step.size[1] - 1 - y;
    var drawn = plan.filter(function (s) { return !s.skipped; });
    this.probeValues = [];
    rows.push("pixel (" + x + ", " + y + ")   pass             colour x 255           framebuffer after it (LSB)");
    for (var k = 1; k <= total; k++) {
      this.render(P.applyShown(plan, k));
      gl.bindFramebuffer(gl.FRAMEBUFFER, this.accumulation.framebuffer);
      var pixel = float ? new Float32Array(4) : new Uint8Array(4);
      gl.readPixels(x, glY, 1, 1, gl.RGBA, float ? gl.FLOAT : gl.UNSIGNED_BYTE, pixel);
      var s = drawn[k - 1];
      this.probeValues.push(Array.from(pixel).slice(0, 3).map(function (c) { return float ? c * 255 : c; }));
      var sign = s.blend === P.ADD ? "+" : s.blend === P.SUB ? "-" : s.blend;
      var value = Array.from(pixel).slice(0, 3).map(function (c) { return (float ? c * 255 : c).toFixed(float ? 2 : 0).padStart(7); }).join("");
      rows.push(("  " + k + ".").padEnd(21) + (sign + (s.map === null ? "" : names[s.map])).padEnd(17) +
                s.gpu.map(function (c) { return (c * 255).toFixed(1).padStart(7); }).join("") + "  " + value);
    }
    if (!total) rows.push("  no pass is drawn: the framebuffer stays black");
    this.probeTable.textContent = rows.join("\n") + "\n(8-bit: each value is the framebuffer's integer; the clamp at 0 shows as 0)";
    this.render(this.current);
  };

  StepView.prototype.state = function () {
    var step = this.step, lights = this.lights;
    var plan = this.current, drawn = plan.filter(function (s) { return !s.skipped; }).length;
    var lightArgs = lights.map(function (l, i) {
      var colour = step.light_colours[i];
      return "--light=" + l[0].map(String).join(",") + "@" + colour.map(String).join(",");
    });
    return {step: step.number, drawn: drawn, passes: this.drawnTotal, shown: this.shown === undefined ? null : this.shown,
            filter: this.fixedPointFilter ? "fixed-point" : "browser", light_world: lights[0][0], light_object: this.objectLights()[0][0], target: this.accumulation.format,
            size: step.size, shot_args: step.shot_model_args.concat(lightArgs, step.shot_rest_args),
            shot_reproduces: drawn === this.drawnTotal && step.zoom === 1,
            probe: this.probe ? {pixel: this.probe, after_each_pass: this.probeValues} : null,
            plan: plan.map(function (s) { return {map: s.map, blend: s.blend, gpu_colour: s.gpu, light: s.light, skipped: s.skipped}; })};
  };

  StepView.prototype.dump = function () {
    [["oim-state", JSON.stringify(this.state())], ["oim-canvas", this.canvas.toDataURL("image/png")]].forEach(function (item) {
      var pre = document.createElement("pre");
      pre.id = item[0];
      pre.textContent = item[1];
      document.body.appendChild(pre);
    });
  };

  // --- the page ---------------------------------------------------------------------------------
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
    if (!LIVE || !P || !G || !window.WebGL2RenderingContext) return;
    var wanted = Number(params.get("step")) || null, dump = params.get("dump") === "1";
    var views = [];
    LIVE.steps.forEach(function (step) {
      var box = document.getElementById("live-" + step.number);
      if (box) views.push(new StepView(box, step));
    });
    LIVE.views = views;  // for a test page's script, and for a curious student's console
    var started = function (view) {
      if (!view.starting) view.starting = view.start();
      return view.starting;
    };
    var target = views.filter(function (v) { return v.step.number === wanted; })[0];
    if (target) {
      fromUrl(target);
      started(target).then(function () {
        if (dump) target.dump();
        else target.section.scrollIntoView();
      });
      if (dump) return;  // headless checks want the one canvas, soon
    } else if (dump && views.length) {
      started(views[0]).then(function () { views[0].dump(); });
      return;
    }
    // The others start when first scrolled into sight: a browser keeps only so many WebGL contexts.
    var observer = new IntersectionObserver(function (entries) {
      entries.forEach(function (entry) {
        if (!entry.isIntersecting) return;
        views.forEach(function (v) { if (v.section === entry.target) started(v); });
      });
    });
    views.forEach(function (v) { observer.observe(v.section); });
  }

  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", main);
  else main();
})();
