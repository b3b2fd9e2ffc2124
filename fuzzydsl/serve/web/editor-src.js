// The editor of fuzzyc serve: CodeMirror 6 with a StreamLanguage for .fz and lint squiggles
// whose diagnostics (and their quick fixes, as lint actions) the page sets from the server's
// /api/analyse answer.
import { EditorView, basicSetup } from "codemirror";
import { EditorState } from "@codemirror/state";
import { StreamLanguage } from "@codemirror/language";
import { setDiagnostics, lintGutter } from "@codemirror/lint";

const KEYWORDS = new Set(["system", "input", "output", "unit", "default", "rules", "if", "then",
  "is", "and", "or", "not", "with", "table", "weight", "when", "for", "very", "somewhat", "extremely", "slightly",
  "partition"]);
const SHAPES = new Set(["triangle", "trapezoid", "gaussian", "gauss2", "bell", "sigmoid",
  "dsigmoid", "psigmoid", "singleton", "constant", "linear", "zshape", "sshape", "pishape",
  "cosine"]);

const fz = StreamLanguage.define({
  name: "fz",
  token(stream) {
    if (stream.eatSpace()) return null;
    if (stream.match(/^#.*/)) return "comment";
    if (stream.match(/^"(?:[^"\\]|\\.)*"?/)) return "string";
    if (stream.match(/^-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?%?/)) return "number";
    const word = stream.match(/^[A-Za-z_][A-Za-z0-9_]*/);
    if (word) {
      const w = word[0].toLowerCase();
      if (KEYWORDS.has(w)) return "keyword";
      if (SHAPES.has(w)) return "variableName.function";
      return "variableName";
    }
    stream.next();
    return "punctuation";
  },
});

export function create(parent, text, onChange) {
  const view = new EditorView({
    parent,
    state: EditorState.create({
      doc: text,
      extensions: [basicSetup, fz, lintGutter(),
        EditorView.updateListener.of((u) => { if (u.docChanged) onChange(u.state.doc.toString()); })],
    }),
  });
  return {
    view,
    getText: () => view.state.doc.toString(),
    setText: (t) => view.dispatch({ changes: { from: 0, to: view.state.doc.length, insert: t } }),
    // diagnostics: [{from, to, severity, message, fixes: [{title, edits: [{from, to, insert}]}]}]
    // with offsets into the current document. A fix is one transaction of all its edits, applied
    // only to the text it was computed for: once the text has changed it is refused (onFix is
    // told) until the next analysis brings fixes for the new text.
    setDiagnostics: (diags, onFix) => {
      const n = view.state.doc.length, doc = view.state.doc;
      const list = diags.map((d) => ({
        from: Math.min(d.from, n), to: Math.min(Math.max(d.to, d.from), n),
        severity: d.severity === "info" ? "info" : d.severity, message: d.message,
        actions: (d.fixes || []).map((f) => ({
          name: f.title,
          apply: (v) => {
            if (!v.state.doc.eq(doc)) { if (onFix) onFix(f, false); return; }
            v.dispatch({ changes: f.edits.map((e) => ({ from: e.from, to: e.to, insert: e.insert })),
              userEvent: "input.fix" });
            if (onFix) onFix(f, true);
          },
        })),
      }));
      view.dispatch(setDiagnostics(view.state, list));
    },
  };
}
