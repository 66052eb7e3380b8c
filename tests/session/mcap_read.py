"""Reading MCAP files back with the ``mcap`` package, messages decoded from their own schemas (test helper)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from mcap.reader import make_reader


@dataclass
class Recording:
    schemas: dict[str, str] = field(default_factory=dict)  # topic -> schema name
    messages: dict[str, list[tuple[int, Any]]] = field(default_factory=dict)  # topic -> (log_time ns, message)

    def times(self, topic: str) -> list[int]:
        return [t for t, _ in self.messages.get(topic, [])]

    def values(self, topic: str) -> list[Any]:
        return [m for _, m in self.messages.get(topic, [])]


def decoder(name: str, data: bytes) -> Callable[[bytes], Any]:
    """The protobuf message class of schema *name* from its FileDescriptorSet *data*."""
    files = descriptor_pb2.FileDescriptorSet.FromString(data)
    pool = descriptor_pool.DescriptorPool()
    for proto in files.file:
        pool.Add(proto)
    cls = message_factory.GetMessageClass(pool.FindMessageTypeByName(name))
    return cls.FromString  # type: ignore[no-any-return]


def read_mcap(path: Path) -> Recording:
    out = Recording()
    decoders: dict[int, Callable[[bytes], Any]] = {}
    with open(path, "rb") as handle:
        reader = make_reader(handle)
        for schema, channel, message in reader.iter_messages(log_time_order=True):
            assert schema is not None and schema.encoding == "protobuf", channel.topic
            if channel.id not in decoders:
                decoders[channel.id] = decoder(schema.name, schema.data)
                out.schemas[channel.topic] = schema.name
            out.messages.setdefault(channel.topic, []).append((message.log_time, decoders[channel.id](message.data)))
    return out
