"""The text stage's parts: ``lexer`` (grammar, tokens, characters), ``transform`` (Lark tree ->
model), ``partition`` (evenly spaced terms), ``messages`` (syntax errors in the user's words).
``fuzzydsl.parser.parse`` joins them."""
