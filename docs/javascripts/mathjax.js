// MathJax settings for pymdownx.arithmatex (generic mode); MathJax itself is the
// SVG build bundled in the site (mkdocs_hooks.py), so math renders offline
window.MathJax = {
  tex: { inlineMath: [["\\(", "\\)"]], displayMath: [["\\[", "\\]"]], processEscapes: true },
  options: { ignoreHtmlClass: ".*|", processHtmlClass: "arithmatex" },
  svg: { fontCache: "global" },
};
