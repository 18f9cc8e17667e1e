"""
NatNet's server side: stream rigid-body poses as Motive does.
"""
from __future__ import annotations
import collections.abc
import typing
__all__: list[str] = ['StreamServer']
class StreamServer:
    """
    A NatNet server on UDP: answers connect, keep-alive and model-definition requests on its command port, and streams frames to the clients that connected (unicast) or to a multicast group (docs/natnet.md).
    """
    def __init__(self, server: str = '127.0.0.1', command_port: typing.SupportsInt | typing.SupportsIndex = 0, data_port: typing.SupportsInt | typing.SupportsIndex = 1511, multicast: bool = False, multicast_group: str = '239.255.42.99', version: str = '4.1', bodies: collections.abc.Sequence[tuple[str, typing.SupportsInt | typing.SupportsIndex]] = [('head', 1), ('tail', 2)], application: str = 'snakecpp natnet-serve') -> None:
        """
        command_port 0: any free port (read it back from command_port). bodies: (name, id) pairs.
        """
    def send_floor_poses(self, head: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(3)"], tail: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(3)"], age: typing.SupportsFloat | typing.SupportsIndex = 0.0, valid: bool = True, height: typing.SupportsFloat | typing.SupportsIndex = 0.05, up_axis: str = 'y') -> None:
        """
        Sends one frame: rigid bodies 1 (head) and 2 (tail) at floor poses (x, y, yaw), level at `height`, captured `age` seconds ago (the stamps give the client that latency).
        """
    def serve_commands(self, seconds: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        Answers the requests that arrive within `seconds` (0: those already queued).
        """
    @property
    def command_port(self) -> int:
        """
        The bound command port (the free one chosen when command_port was 0).
        """
    @property
    def connects(self) -> int:
        """
        Connect requests answered (with the server info) so far.
        """
    @property
    def frame(self) -> int:
        """
        The last frame number sent.
        """
    @property
    def frames_sent(self) -> int:
        """
        Frames sent so far (to each unicast subscriber, or once to the multicast group).
        """
    @property
    def subscribers(self) -> int:
        """
        Unicast clients that get the next frame.
        """
