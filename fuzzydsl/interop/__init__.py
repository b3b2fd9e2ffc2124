"""Other tools' formats: MATLAB ``.fis``, IEC 61131-7 ``.fcl``, fuzzylite ``.fll``.

``formats.py`` is the registry (extension -> reader and writer); ``common.py`` what the readers
and writers share. Each format module reads only the model and knows only its own vocabulary.
"""
