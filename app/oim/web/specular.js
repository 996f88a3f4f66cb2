// Specular highlights on the live page (issue 25): plan.js's planLights with each light's highlight
// added, as oim.core.lighting.passes.plan_specular plans it, and the squaring pass's copy.
//
// H = normalize(L + V) per light, V the infinite viewer's direction in world space, brought into
// object space as the light is (plan.js lightToObject). N.H is one more group of passes over the six
// maps, white, additive first, in a target of its own (light SPECULAR + i); then a clamp on a float
// target, log2(n) squarings (the target copied, then drawn with DST_COLOR, ZERO: d <- d x d), and
// the tint Cl Cs. live.js draws "square" and "tint" with DST_COLOR, ZERO; a square reads the copy.
(function (root) {
  "use strict";
  var P = root.OimPlan;
  var SQUARE = "square", TINT = "tint";
  function constants() { return root.OIM_LIVE.constants; }

  function step(map, colour, blend, reason, skipped, light) {
    return {map: map, colour: colour, blend: blend, reason: reason, skipped: skipped || "", light: light};
  }

  // passes._skipped_below_half_lsb: a pass whose fragment rounds to 0 at every texel of a fixed-point target.
  function skippedBelowHalfLsb(s, maxima, quantised) {
    if (s.skipped) return s;
    var colour = quantised ? s.colour.map(P.colour8bit) : s.colour;
    var largest = Math.max.apply(null, colour) * maxima[s.map];
    if (largest >= constants().HALF_LSB) return s;
    return step(s.map, s.colour, s.blend, s.reason, "adds at most " + (largest * 255).toFixed(3) + " LSB before rounding: its fragment rounds to 0", s.light);
  }

  function halfVector(light, viewer) {
    var h = [0, 1, 2].map(function (i) { return light[i] + viewer[i]; });
    var length = Math.sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    return length < 1e-12 ? null : h.map(function (c) { return c / length; });
  }

  // passes.plan_specular for light `index`: half the object-space half vector, Cl the light's colour.
  function planSpecular(half, lightColour, specularColour, shininess, o, index) {
    var group = constants().MAX_LIGHTS + index;
    var quantised = o.quantisedColour === undefined ? o.targetClamps : o.quantisedColour;
    var steps = P.planPasses(half, [1, 1, 1], [1, 1, 1], {order: "additive-first", mapMax: o.mapMax, targetClamps: false,
                                                          quantisedColour: quantised, lightIndex: group});
    if (o.targetClamps && o.mapMax) steps = steps.map(function (s) { return skippedBelowHalfLsb(s, o.mapMax, quantised); });
    if (!o.targetClamps) steps.push(step(null, [0, 0, 0], P.CLAMP, "max(0, N.H)", "", group));
    for (var power = 2; power <= shininess; power *= 2) steps.push(step(null, [1, 1, 1], SQUARE, "square: (N.H)^" + power, "", group));
    var tint = lightColour.map(function (c, i) { return c * specularColour[i]; });
    var peak = Math.max.apply(null, tint);
    var scale = o.targetClamps && peak > 1 ? 1 / peak : 1;
    steps.push(step(null, tint.map(function (c) { return c * scale; }), TINT, "times Cl Cs", "", group));
    if (scale !== 1) {  // passes._scale_up_passes: doublings, then the rest
      var doublings = Math.max(0, Math.floor(Math.log2(peak))), rest = peak / Math.pow(2, doublings);
      var factors = [];
      for (var d = 0; d < doublings; d++) factors.push(2);
      if (rest > 1 + 1e-9) factors.push(rest);
      factors.forEach(function (f) { steps.push(step(null, [f - 1, f - 1, f - 1], P.SCALE_UP, "scale the framebuffer by " + f.toFixed(3), "", group)); });
    }
    return steps;
  }

  // planLights with o.specular = {colour, shininess, viewer_world, lights_world, world_to_object}: each
  // light's highlight after every light's diffuse passes, before the global ones (ambient, base colour).
  var planLights = P.planLights;
  P.planLights = function (lights, material, o) {
    var steps = planLights(lights, material, o), specular = o.specular;
    if (!specular || !specular.colour.some(function (c) { return c > 0; })) return steps;
    var highlight = [];
    specular.lights_world.forEach(function (world, index) {
      var half = halfVector(world.map(function (c) { var n = Math.hypot(world[0], world[1], world[2]); return c / n; }), specular.viewer_world);
      var object = half ? P.lightToObject(half, specular.world_to_object) : [0, 0, 0];
      highlight = highlight.concat(planSpecular(object, lights[index][1], specular.colour, specular.shininess, o, index));
    });
    var tail = steps.length;
    while (tail > 0 && steps[tail - 1].light === P.GLOBAL) tail--;
    return steps.slice(0, tail).concat(highlight, steps.slice(tail));
  };

  // The squaring pass reads a copy of its target at its own pixel: the target blitted into `copy`
  // (a target of the same format), the target bound again.
  function copyForSquare(gl, target, copy, width, height) {
    gl.bindFramebuffer(gl.READ_FRAMEBUFFER, target.framebuffer);
    gl.bindFramebuffer(gl.DRAW_FRAMEBUFFER, copy.framebuffer);
    gl.blitFramebuffer(0, 0, width, height, 0, 0, width, height, gl.COLOR_BUFFER_BIT, gl.NEAREST);
    gl.bindFramebuffer(gl.FRAMEBUFFER, target.framebuffer);
    return copy.texture;
  }

  root.OimSpecular = {planSpecular: planSpecular, copyForSquare: copyForSquare, SQUARE: SQUARE, TINT: TINT};
})(typeof window !== "undefined" ? window : globalThis);
