// The live page's WebGL2 helpers (live.js draws with them): the model's arrays inflated from the
// scripts, the mesh unindexed with each triangle's corners, programs, map textures and targets.
(function () {
  "use strict";
  var LIVE = window.OIM_LIVE;

  // --- the model's arrays: zlib + base64 in the script, inflated by the browser ---------------
  var arrays = {};
  function inflate(text) {
    var bytes = Uint8Array.from(atob(text), function (c) { return c.charCodeAt(0); });
    var stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("deflate"));
    return new Response(stream).arrayBuffer();
  }
  function modelArrays(id) {
    if (!arrays[id]) {
      var m = LIVE.models[id], sizes = Object.keys(m.maps);
      var parts = [m.positions, m.uvs, m.texture_uvs || m.uvs, m.normals, m.indices, m.base_colour.rgb];
      var normalSizes = Object.keys(m.normal_maps || {});  // DOT3's RGB normal map, three planes, where a step draws it
      sizes.forEach(function (size) { parts = parts.concat(m.maps[size]); });
      normalSizes.forEach(function (size) { parts = parts.concat(m.normal_maps[size]); });
      arrays[id] = Promise.all(parts.map(inflate)).then(function (b) {
        var maps = {}, normalMaps = {}, bytes = function (x) { return new Uint8Array(x); }, first = 6 + 6 * sizes.length;
        sizes.forEach(function (size, i) { maps[size] = b.slice(6 + 6 * i, 12 + 6 * i).map(bytes); });
        normalSizes.forEach(function (size, i) { normalMaps[size] = b.slice(first + 3 * i, first + 3 + 3 * i).map(bytes); });
        return {positions: new Float32Array(b[0]), uvs: new Float32Array(b[1]), textureUvs: new Float32Array(b[2]), normals: new Float32Array(b[3]),
                indices: new Uint32Array(b[4]), baseColour: new Uint8Array(b[5]), maps: maps, normalMaps: normalMaps};
      });
    }
    return arrays[id];
  }

  // The mesh unindexed, each vertex with its triangle's three corners and their map coordinates
  // (exact_uv.glsl interpolates the map coordinate itself from them).
  function triangleCorners(a) {
    var count = a.indices.length, names = ["a", "b", "c"], out = {};
    var add = function (name, size) { out[name] = {size: size, data: new Float32Array(count * size)}; };
    add("in_position", 3); add("in_uv", 2); add("in_texture_uv", 2); add("in_normal", 3);
    names.forEach(function (n) { add("corner_" + n, 3); add("corner_uv_" + n, 2); add("corner_texture_uv_" + n, 2); });
    for (var i = 0; i < count; i++) {
      var first = i - i % 3;
      out.in_position.data.set(a.positions.subarray(3 * a.indices[i], 3 * a.indices[i] + 3), 3 * i);
      out.in_uv.data.set(a.uvs.subarray(2 * a.indices[i], 2 * a.indices[i] + 2), 2 * i);
      out.in_texture_uv.data.set(a.textureUvs.subarray(2 * a.indices[i], 2 * a.indices[i] + 2), 2 * i);
      out.in_normal.data.set(a.normals.subarray(3 * a.indices[i], 3 * a.indices[i] + 3), 3 * i);
      for (var k = 0; k < 3; k++) {
        var v = a.indices[first + k];
        out["corner_" + names[k]].data.set(a.positions.subarray(3 * v, 3 * v + 3), 3 * i);
        out["corner_uv_" + names[k]].data.set(a.uvs.subarray(2 * v, 2 * v + 2), 2 * i);
        out["corner_texture_uv_" + names[k]].data.set(a.textureUvs.subarray(2 * v, 2 * v + 2), 2 * i);
      }
    }
    return out;
  }

  // --- GL helpers -------------------------------------------------------------------------------
  function compile(gl, sources) {
    var program = gl.createProgram();
    [[gl.VERTEX_SHADER, sources.VERTEX_SHADER], [gl.FRAGMENT_SHADER, sources.FRAGMENT_SHADER]].forEach(function (s) {
      var shader = gl.createShader(s[0]);
      gl.shaderSource(shader, s[1]);
      gl.compileShader(shader);
      if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(shader));
      gl.attachShader(program, shader);
    });
    gl.linkProgram(program);
    if (!gl.getProgramParameter(program, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(program));
    return program;
  }

  // A map with its mip levels made once; each step sets its own filtering when it binds it (useMap).
  function mapTexture(gl, size, bytes) {
    // LUMINANCE reads back (L, L, L, 1): the grey swizzle the GL back end gives its R8 maps.
    var texture = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, texture);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.LUMINANCE, size, size, 0, gl.LUMINANCE, gl.UNSIGNED_BYTE, bytes);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
    gl.generateMipmap(gl.TEXTURE_2D);
    return texture;
  }

  function useMap(gl, texture, filtering, maxLevel) {
    gl.bindTexture(gl.TEXTURE_2D, texture);
    var filter = filtering === "nearest" ? gl.NEAREST : gl.LINEAR;
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAX_LEVEL, filtering === "mipmap" ? maxLevel : 0);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, filtering === "mipmap" ? gl.LINEAR_MIPMAP_LINEAR : filter);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, filter);
  }

  // A framebuffer of one format with a depth buffer; float formats where the browser allows them.
  function renderTarget(gl, format, width, height) {
    var formats = {"8bit": [gl.RGBA8, gl.UNSIGNED_BYTE], "16f": [gl.RGBA16F, gl.HALF_FLOAT], "32f": [gl.RGBA32F, gl.FLOAT]};
    var texture = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, texture);
    gl.texImage2D(gl.TEXTURE_2D, 0, formats[format][0], width, height, 0, gl.RGBA, formats[format][1], null);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    var depth = gl.createRenderbuffer();
    gl.bindRenderbuffer(gl.RENDERBUFFER, depth);
    gl.renderbufferStorage(gl.RENDERBUFFER, gl.DEPTH_COMPONENT24, width, height);
    var framebuffer = gl.createFramebuffer();
    gl.bindFramebuffer(gl.FRAMEBUFFER, framebuffer);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, texture, 0);
    gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.RENDERBUFFER, depth);
    var complete = gl.checkFramebufferStatus(gl.FRAMEBUFFER) === gl.FRAMEBUFFER_COMPLETE;
    return complete ? {framebuffer: framebuffer, texture: texture, format: format} : null;
  }

  // The float format this browser can render to and blend into, or "8bit" with the reason.
  function targetFormat(gl, wanted) {
    if (wanted === "8bit") return {format: "8bit", note: ""};
    var floats = gl.getExtension("EXT_color_buffer_float");
    var halves = floats || gl.getExtension("EXT_color_buffer_half_float");
    if (wanted === "32f" && floats && gl.getExtension("EXT_float_blend")) return {format: "32f", note: ""};
    if (halves) return {format: "16f", note: wanted === "32f" ? "this browser cannot blend into RGBA32F (no EXT_float_blend): drawn on RGBA16F" : ""};
    return {format: "8bit", note: "this browser cannot render to a float target (no EXT_color_buffer_float): drawn on RGBA8, which clamps"};
  }

  window.OimGl = {modelArrays: modelArrays, triangleCorners: triangleCorners, compile: compile, mapTexture: mapTexture, useMap: useMap,
                  renderTarget: renderTarget, targetFormat: targetFormat};
})();
