"""Other tools' formats in and out: 3DSSPP batch files (:mod:`.threedsspp`), flat
columns for CSV and Parquet (:mod:`.columns`), motion-capture and CSV frame readers
(:mod:`.frames`). Everything here is pure: text or arrays in, this API's JSON dicts or
typed columns out."""
