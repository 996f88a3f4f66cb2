"""The live tour page's script and style (plan.js, live.js, ways.js, live.css, ...), copied beside index.html by `oim tour`."""
