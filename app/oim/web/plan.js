// The OIM pass plan in JavaScript: a port of oim.core.lighting.passes (plan_lights, plan_passes,
// apply_user_choices, light_groups), rule for rule, for when the student moves the light. The page
// starts from the plan Python exported; tests/test_live_page.py holds this port against the Python
// plan for many lights. Constants (HALF_LSB, MAX_LIGHTS) come from Python through steps.js.
(function (root) {
  "use strict";

  var ADD = "add", SUB = "reverse-subtract", SCALE_UP = "scale-up", CLAMP = "clamp-at-zero", MODULATE = "multiply";
  var GLOBAL = -1;
  var AXES = "xyz";

  function constants() {
    return (root.OIM_LIVE && root.OIM_LIVE.constants) || root.OIM_PLAN_CONSTANTS;
  }

  // Python's round(): half to even (Math.round rounds half up).
  function roundHalfEven(x) {
    var r = Math.round(x);
    return (Math.abs(x % 1) === 0.5 && r % 2 !== 0) ? r - 1 : r;
  }

  function colour8bit(value) {
    return roundHalfEven(Math.min(Math.max(value, 0), 1) * 255) / 255;
  }

  function step(map, colour, blend, reason, skipped, light) {
    return {map: map, colour: colour, blend: blend, reason: reason, skipped: skipped || "", light: light};
  }

  function signed(x) {
    return (x >= 0 ? "+" : "") + x.toFixed(3);
  }

  // The largest value the additive passes can sum to in any channel: at most sum k_i max(map_i),
  // and at most |k| (the normal is a unit vector).
  function additivePeak(additive, maxima) {
    var best = 0;
    for (var channel = 0; channel < 3; channel++) {
      var byMaps = 0, squares = 0;
      additive.forEach(function (s) {
        var w = s.colour[channel];
        byMaps += w * maxima[s.map];
        squares += w * w;
      });
      if (additive.length) best = Math.max(best, Math.min(byMaps, Math.sqrt(squares)));
    }
    return best;
  }

  // A pass whose fragment rounds to 0 at every texel of a fixed-point target changes no pixel.
  function skippedBelowHalfLsb(s, maxima, quantised) {
    if (s.skipped) return s;
    var colour = s.colour.map(function (c) { return quantised ? colour8bit(c) : c; });
    var largest = Math.max.apply(null, colour) * maxima[s.map];
    if (largest >= constants().HALF_LSB) return s;
    return step(s.map, s.colour, s.blend, s.reason, "adds at most " + (largest * 255).toFixed(3) + " LSB before rounding: its fragment rounds to 0", s.light);
  }

  function scaled(s, scale) {
    var out = step(s.map, s.colour.map(function (c) { return c * scale; }), s.blend,
                   s.reason + ", scaled by " + scale.toFixed(3) + " against saturation", s.skipped, s.light);
    if (s.lightColour) out.lightColour = s.lightColour.map(function (c) { return c * scale; });
    return out;
  }

  function scaleUpPasses(factor, light) {
    if (!isFinite(factor)) throw new Error("cannot scale the framebuffer by " + factor);
    var doublings = factor > 1 ? Math.max(0, Math.floor(Math.log2(factor))) : 0;
    var rest = factor / Math.pow(2, doublings);
    var factors = [];
    for (var i = 0; i < doublings; i++) factors.push(2);
    if (rest > 1 + 1e-9) factors.push(rest);
    return factors.map(function (f) {
      return step(null, [f - 1, f - 1, f - 1], SCALE_UP, "scale the framebuffer by " + f.toFixed(3) + " (the additive sum peaked at " + factor.toFixed(3) + " > 1)", "", light);
    });
  }

  function ambientPasses(ambient, material, targetClamps) {
    var colour = ambient.map(function (a, i) { return a * material[i]; });
    if (!colour.some(function (c) { return c > 0; })) return [];
    var steps = [];
    if (!targetClamps) steps.push(step(null, [0, 0, 0], CLAMP, "max(0, framebuffer): a float target does not clamp, " +
                                   "and the ambient must not be added to a negative diffuse term", "", GLOBAL));
    steps.push(step(null, colour, ADD, "ambient Ca Cd, after the subtractive passes so they cannot eat into it", "", GLOBAL));
    return steps;
  }

  // options: order, mapMax (or null), ambient, targetClamps, quantisedColour, lightIndex
  function planPasses(light, lightColour, material, o) {
    var base = lightColour.map(function (cl, i) { return cl * material[i]; });
    var quantised = o.quantisedColour === undefined || o.quantisedColour === null ? o.targetClamps : o.quantisedColour;
    var maxima = o.mapMax || [1, 1, 1, 1, 1, 1];
    var additive = [], subtractive = [];
    var names = constants().MAP_NAMES;
    for (var axis = 0; axis < 3; axis++) {
      var component = light[axis];
      if (component === 0) continue;
      var weight = Math.abs(component);
      var colour = [weight * base[0], weight * base[1], weight * base[2]];
      var lit = component > 0 ? 0 : 1;  // the half of the normal that faces the light
      var name = "L" + AXES[axis] + "=" + signed(component);
      [[additive, 2 * axis + lit, "add", ADD], [subtractive, 2 * axis + 1 - lit, "subtract", SUB]].forEach(function (g) {
        var reason = name + ": " + g[2] + " " + weight.toFixed(3) + " " + names[g[1]];
        if (g[3] === SUB && o.order === "additive-first") reason += " after the additive passes";
        var empty = o.mapMax && maxima[g[1]] <= 0 ? "map " + names[g[1]] + " is empty" : "";
        var term = step(g[1], colour, g[3], reason, empty, o.lightIndex || 0);
        term.lightColour = base;  // PassStep.light_colour: Cl Cd, which DOT3 multiplies by (ways.js)
        g[0].push(term);
      });
    }
    var peak = additivePeak(additive.filter(function (s) { return !s.skipped; }), maxima);
    var tail = [];
    if (o.targetClamps) {
      additive.concat(subtractive).forEach(function (s) { if (!s.skipped) peak = Math.max(peak, Math.max.apply(null, s.colour)); });
      if (peak > 1) {
        var scale = 1 / peak;
        additive = additive.map(function (s) { return scaled(s, scale); });
        subtractive = subtractive.map(function (s) { return scaled(s, scale); });
        tail = scaleUpPasses(peak, o.lightIndex || 0);
      }
      if (o.mapMax) {  // decided on the colours as drawn, after any scaling
        additive = additive.map(function (s) { return skippedBelowHalfLsb(s, maxima, quantised); });
        subtractive = subtractive.map(function (s) { return skippedBelowHalfLsb(s, maxima, quantised); });
      }
    }
    var diffuse = o.order === "additive-first" ? additive.concat(subtractive) : subtractive.concat(additive);
    return diffuse.concat(tail, ambientPasses(o.ambient || [0, 0, 0], material, o.targetClamps));
  }

  // lights: [[direction in object space, colour], ...]; options as planPasses plus colourTexture, ambientFirst.
  function planLights(lights, material, o) {
    if (lights.length < 1 || lights.length > constants().MAX_LIGHTS) throw new Error("from 1 to " + constants().MAX_LIGHTS + " lights");
    var steps = [];
    lights.forEach(function (l, index) {
      steps = steps.concat(planPasses(l[0], l[1], material, {order: o.order, mapMax: o.mapMax, targetClamps: o.targetClamps,
                                                             quantisedColour: o.quantisedColour, lightIndex: index}));
    });
    var ambient = ambientPasses(o.ambient || [0, 0, 0], material, o.targetClamps);
    if (o.ambientFirst) {
      var gain = 1;
      steps.forEach(function (s) { if (s.blend === SCALE_UP && s.light === 0) gain *= 1 + s.colour[0]; });
      var reason = "ambient Ca Cd first, as the original did (it laid depth)" + (gain > 1 ? ", scaled by " + (1 / gain).toFixed(3) + " with light 1" : "");
      ambient = ambient.filter(function (s) { return s.blend === ADD; }).map(function (s) {
        return step(null, s.colour.map(function (c) { return c / gain; }), ADD, reason, "", 0);
      });
      steps = ambient.concat(steps);
    } else {
      steps = steps.concat(ambient);
    }
    if (o.colourTexture) steps.push(step(null, [1, 1, 1], MODULATE, "times the base-colour texture (the original's eighth pass)", "", GLOBAL));
    return steps;
  }

  // The plan cut after `shown` drawn passes (null: all of them).
  function applyShown(plan, shown) {
    if (shown === null || shown === undefined) return plan;
    var cut = function (s) { return s.skipped ? s : Object.assign({}, s, {skipped: "after the pass shown"}); };
    var drawn = [];
    plan.forEach(function (s, i) { if (!s.skipped) drawn.push(i); });
    if (shown <= 0) return plan.map(cut);
    if (shown >= drawn.length) return plan;
    var last = drawn[shown - 1];
    return plan.map(function (s, i) { return i <= last ? s : cut(s); });
  }

  // The drawn passes of each light, in order of light, and the global ones (ambient, base colour).
  function lightGroups(plan) {
    var drawn = plan.filter(function (s) { return !s.skipped; });
    var lights = [];
    drawn.forEach(function (s) { if (s.light !== GLOBAL && lights.indexOf(s.light) < 0) lights.push(s.light); });
    lights.sort(function (a, b) { return a - b; });
    return {groups: lights.map(function (l) { return drawn.filter(function (s) { return s.light === l; }); }),
            tail: drawn.filter(function (s) { return s.light === GLOBAL; })};
  }

  // The colour the GPU is given for a pass (oim.core.lighting.emulate.pass_colour).
  function gpuColour(s, quantised) {
    return quantised ? s.colour.map(colour8bit) : s.colour.slice();
  }

  // A world-space light into object space as SceneRenderer.frame does it: normalised in float64
  // (light_to_object), then the float32 inverse of the model matrix and a float32 normalise (glm).
  function lightToObject(world, worldToObject) {
    var f = Math.fround;
    var length = Math.sqrt(world[0] * world[0] + world[1] * world[1] + world[2] * world[2]);
    var v = world.map(function (c) { return f(c / length); });
    var m = worldToObject;  // 9 floats, column after column
    var r = [0, 1, 2].map(function (row) {
      return f(f(f(m[row] * v[0]) + f(m[3 + row] * v[1])) + f(m[6 + row] * v[2]));
    });
    var inverse = f(1 / f(Math.sqrt(f(f(f(r[0] * r[0]) + f(r[1] * r[1])) + f(r[2] * r[2])))));
    return r.map(function (c) { return f(c * inverse); });
  }

  var api = {planLights: planLights, planPasses: planPasses, applyShown: applyShown, lightGroups: lightGroups,
             gpuColour: gpuColour, colour8bit: colour8bit, lightToObject: lightToObject,
             ADD: ADD, SUB: SUB, SCALE_UP: SCALE_UP, CLAMP: CLAMP, MODULATE: MODULATE, GLOBAL: GLOBAL};
  root.OimPlan = api;
  if (typeof module !== "undefined" && module.exports) module.exports = api;
})(typeof window !== "undefined" ? window : globalThis);
