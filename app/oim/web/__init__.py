"""The live tour page's scripts and style (plan.js, gl.js, ways.js, live.js and its live_*.js parts, live.css),
copied beside index.html by `oim tour`."""
