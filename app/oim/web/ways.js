// The live page's historical ways that need a program of their own (live.js draws blending and the
// accumulation buffer itself): multitexture, runs of same-sign terms summed by two or four texture
// units in one pass (strategies.combined), and DOT3, one pass a light of the RGB normal map dotted
// with the light (strategies.one_draw_a_light, dot3_draw). The draws as `oim shot --strategy NAME`
// groups them, each drawn with strategy_multitex.glsl or strategy_dot3.glsl (live_page.way_program:
// the page's map coordinate and 8-bit filter swapped in), its colours as draw_kinds gives them.
(function () {
  "use strict";
  var P = window.OimPlan, G = window.OimGl;
  var UNITS = {multitex2: 2, multitex4: 4};  // strategies.STRATEGIES' texture_units
  var WAYS = ["multitex2", "multitex4", "dot3"];
  var PROGRAMS = [];
  WAYS.forEach(function (way) { PROGRAMS.push(way + "_8bit", way + "_float"); });

  // strategies.is_term: a map times its colour, added or subtracted.
  function isTerm(s) { return s.map !== null && (s.blend === P.ADD || s.blend === P.SUB); }

  // strategies.combined(units): consecutive same-sign terms, up to `units` a draw; other steps one pass each.
  function combined(steps, units) {
    var draws = [], run = [];
    var flush = function () { draws.push({kind: "combine", terms: run, blend: run[0].blend}); run = []; };
    steps.forEach(function (s) {
      if (run.length && (!isTerm(s) || s.blend !== run[0].blend || run.length === units)) flush();
      if (isTerm(s)) run.push(s); else draws.push({kind: "pass", step: s});
    });
    if (run.length) flush();
    return draws;
  }

  // strategies.dot3_draw: Cl Cd as the plan made it; the light the terms' signed weights factor into,
  // the brightest channel's weights over their length.
  function dot3Draw(terms) {
    var weights = [[0, 0, 0], [0, 0, 0], [0, 0, 0]];
    terms.forEach(function (s) {
      var sign = (s.blend === P.SUB ? -1 : 1) * (s.map % 2 === 0 ? 1 : -1);
      weights[s.map >> 1] = s.colour.map(function (c) { return sign * c; });
    });
    var lengths = [0, 1, 2].map(function (c) { return Math.sqrt(weights[0][c] * weights[0][c] + weights[1][c] * weights[1][c] + weights[2][c] * weights[2][c]); });
    var brightest = 0;
    for (var c = 1; c < 3; c++) if (lengths[c] > lengths[brightest]) brightest = c;
    if (lengths[brightest] === 0) return {kind: "dot3", terms: terms, colour: [0, 0, 0], light: [0, 0, 0]};
    if (!terms[0].lightColour) throw new Error("a dot3 draw takes Cl Cd from the plan's terms, and one has none");
    return {kind: "dot3", terms: terms, colour: terms[0].lightColour, light: [0, 1, 2].map(function (a) { return weights[a][brightest] / lengths[brightest]; })};
  }

  // strategies.one_draw_a_light(dot3_draw): the light's terms one draw where its first term was.
  function oneDrawALight(steps) {
    var terms = steps.filter(isTerm), draws = [];
    steps.forEach(function (s) {
      if (!isTerm(s)) draws.push({kind: "pass", step: s});
      else if (s === terms[0]) draws.push(dot3Draw(terms));
    });
    return draws;
  }

  // Strategy.draws: each light's steps grouped, the global steps after them one pass each.
  function draws(way, steps) {
    var parts = P.lightGroups(steps), out = [];
    parts.groups.forEach(function (group) { out = out.concat(UNITS[way] ? combined(group, UNITS[way]) : oneDrawALight(group)); });
    return out.concat(parts.tail.map(function (s) { return {kind: "pass", step: s}; }));
  }

  // DOT3's (N + 1) / 2 map: three grey planes of 8 bits, made once a model and size.
  function normalMaps(view) {
    var R = view.renderer, key = "dot3 " + view.step.model + "@" + view.step.map_size;
    var planes = view.arrays.normalMaps && view.arrays.normalMaps[view.step.map_size];
    if (!planes) throw new Error("no RGB normal map for DOT3 in this step's model");
    if (!R.mapSets[key]) R.mapSets[key] = planes.map(function (bytes) { return G.mapTexture(R.gl, view.step.map_size, bytes); });
    return R.mapSets[key];
  }

  var asGiven = function (colour, quantised) { return quantised ? colour.map(P.colour8bit) : colour.slice(); };  // draw_kinds._as_given

  // One mesh draw of a way's program, blended ONE, ONE with its sign, under the passes' depth rules
  // (depth laid before the first draw, then LEQUAL without depth writes).
  function meshDraw(view, d, way, target) {
    var gl = view.gl, step = view.step, eight = target.format === "8bit", quantised = view.precisionNow().quantised;
    var program = view.renderer.programs[way + (eight ? "_8bit" : "_float")];
    var at = function (name) { return gl.getUniformLocation(program, name); };
    gl.bindFramebuffer(gl.FRAMEBUFFER, target.framebuffer);
    gl.viewport(0, 0, step.size[0], step.size[1]);
    gl.enable(gl.DEPTH_TEST);
    gl.depthFunc(gl.LEQUAL);
    gl.depthMask(false);
    gl.enable(gl.BLEND);
    gl.blendFunc(gl.ONE, gl.ONE);
    gl.blendEquation(d.blend === P.SUB ? gl.FUNC_REVERSE_SUBTRACT : gl.FUNC_ADD);
    gl.useProgram(program);
    gl.bindVertexArray(view.mesh.arrays[way + (eight ? "_8bit" : "_float")]);
    gl.uniformMatrix4fv(at("model_view_projection"), false, step.model_view_projection);
    gl.uniform1i(at("use_texture_uv"), 0);
    gl.uniform2f(at("viewport_size"), step.size[0], step.size[1]);
    gl.uniform1i(at("fixed_point_filter"), view.settings.filtering === "bilinear" ? 1 : 0);
    gl.uniform1i(at("two_sided"), step.two_sided ? 1 : 0);
    var filtering = view.settings.filtering, level = step.max_mip_level, bind = function (unit, texture) {
      gl.activeTexture(gl.TEXTURE0 + unit);
      G.useMap(gl, texture, filtering, level);
    };
    if (d.kind === "combine") {  // gl/strategy_draws._combine_uniforms
      var units = UNITS[way], colours = [], samplers = [], partners = [];
      for (var k = 0; k < units; k++) {
        var s = d.terms[k];
        colours = colours.concat(s ? s.gpu : [0, 0, 0]);
        samplers.push(k);
        partners.push(units + k);
        if (s) { bind(k, view.maps[s.map]); bind(units + k, view.maps[s.map ^ 1]); }
      }
      gl.uniform1iv(at("term_maps[0]"), samplers);
      gl.uniform1iv(at("partner_maps[0]"), partners);
      gl.uniform3fv(at("term_colours[0]"), colours);
      gl.uniform1i(at("term_count"), d.terms.length);
    } else {  // _dot3_uniforms
      var planes = normalMaps(view);
      ["normal_map", "normal_map_g", "normal_map_b"].forEach(function (name, unit) { bind(unit, planes[unit]); gl.uniform1i(at(name), unit); });
      gl.uniform3fv(at("light_as_colour"), asGiven(d.light.map(function (c) { return (c + 1) / 2; }), quantised));
      gl.uniform3fv(at("back_light_as_colour"), asGiven(d.light.map(function (c) { return (1 - c) / 2; }), quantised));
      gl.uniform3fv(at("dot3_colour"), asGiven(d.colour, quantised));
    }
    gl.activeTexture(gl.TEXTURE0);
    gl.drawArrays(gl.TRIANGLES, 0, view.mesh.vertexCount);
    gl.depthMask(true);
    gl.blendEquation(gl.FUNC_ADD);
  }

  // The steps (one target's: a light's, or with one light all of them) drawn the way's way into a cleared target.
  function draw(view, way, steps, target) {
    view.clear(target);
    view.layDepth(target);  // the same as the first pass laying it with blending off: 0 + x is x
    draws(way, steps).forEach(function (d) {
      if (d.kind === "pass") view.drawPasses([d.step], target, false);
      else meshDraw(view, d, way, target);
    });
  }

  // The draws as metrics.json's oim.passes names them: {draw: its kind, maps: the maps it reads}.
  function describe(way, steps) {
    var names = window.OIM_LIVE.constants.MAP_NAMES, name = function (s) { return names[s.map]; };
    return draws(way, steps).map(function (d) {
      if (d.kind === "pass") return {draw: "blend", maps: d.step.map === null ? [] : [name(d.step)]};
      return {draw: d.kind, maps: (d.terms || []).map(name)};
    });
  }

  window.OimWays = {WAYS: WAYS, PROGRAMS: PROGRAMS, draws: draws, draw: draw, describe: describe, handles: function (way) { return WAYS.indexOf(way) >= 0; }};
})();
