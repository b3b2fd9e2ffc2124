// Bundles editor-src.js (CodeMirror 6 + the .fz mode) into ../static/editor.js, one file the
// page loads with no network. Run: npm ci && npm run build (the built file is committed).
import { build } from "esbuild";

await build({
  entryPoints: ["editor-src.js"],
  bundle: true,
  minify: true,
  format: "iife",
  globalName: "FzEditor",
  outfile: "../static/editor.js",
  legalComments: "eof",
});
