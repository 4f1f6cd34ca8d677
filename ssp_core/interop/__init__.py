"""Other tools' formats in and out, and batches of files: 3DSSPP batch files
(:mod:`.threedsspp`), typed results as flat columns for CSV and Parquet (:mod:`.columns`),
motion files from JSON, CSV or C3D (:mod:`.frames`), tasks as table rows in JSON Lines,
CSV and Parquet files (:mod:`.tables`) and ``ssp batch`` over them, in process or on Dask
(:mod:`.scale`); every text file and uploaded text decoded by :mod:`.textfile`."""
