"""An MCAP file of a run, with Foxglove's well-known schemas (recording.topics), written by foxglove-sdk."""

from __future__ import annotations

from pathlib import Path

from flipwalker.recording.channels import Frame


class McapLog:
    """Writes every Frame published to it into `path` (overwritten), onboard camera frames included."""

    camera = True  # it wants the onboard camera's JPEGs

    def __init__(self, path, metadata: dict | None = None):
        import foxglove

        from flipwalker.recording.topics import Topics

        self.path = Path(path)
        self._context = foxglove.Context()
        self._writer = foxglove.open_mcap(str(self.path), allow_overwrite=True, context=self._context)
        from flipwalker.versions import versions

        if metadata:
            self._writer.write_metadata("flipwalker", {k: str(v) for k, v in metadata.items()})
        self._writer.write_metadata("versions", {k: str(v) for k, v in versions().items()})  # what it ran on
        self._topics = Topics(self._context)

    def publish(self, frame: Frame) -> None:
        self._topics.log(frame)

    def close(self) -> None:
        """Finish the file (its summary and index); nothing is readable before."""
        self._writer.close()
