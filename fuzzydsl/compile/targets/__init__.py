"""Cross targets of the generated C: toolchains (``toolchains``), size and cycle measurements
(``size``, behind ``fuzzyc compile --report size``) and the Arduino library folder
(``arduino``, ``fuzzyc compile --target arduino``)."""
