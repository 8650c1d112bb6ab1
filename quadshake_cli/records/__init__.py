"""The records' format, the bottom layer hal, study and analysis share (docs/records.md).

- `layout`: the file and folder names of a sessions folder.
- `atomic`: the one atomic write (temp file → flush → fsync → rename → fsync of the folder).
- `jsonl`: JSON-lines files (events.jsonl, insilico.jsonl): the appender and the reader, torn tails.
- `recording`: the handshake CSV (columns, units, state labels; its one writer and one reader).
- `schema`: the vocabularies (phases, groups, ratings) and the versioned schema of session.yaml
  and events.jsonl.

Nothing here imports the rest of quadshake (only `quadshake_cli.paths`, if ever needed).
"""
