"""A stranger without the token, flooding a server on loopback: `python flood_client.py PORT IDLE PIPELINED
SECONDS`. IDLE connections send nothing; PIPELINED ones send `GET /panel.js` four at a time and read the
answers, for ever; each is opened again at once whenever the server closes it. Prints "ready" once every
connection was opened, and "opened N" (how many connections in all) when it ends after SECONDS or on EOF
on stdin. Bounded by design: 127.0.0.1 only, at most 500 connections, at most 60 s."""

import asyncio
import os
import sys

HOST = "127.0.0.1"
PANEL = b"GET /panel.js HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n" * 4


async def idle(reader, writer):
    await reader.read()  # until the server closes it


async def pipelined(reader, writer):
    while True:
        writer.write(PANEL)
        await writer.drain()
        if not await reader.read(65536):
            return


async def again(port, count, talk):
    """Open a connection, `talk` over it until the server closes it, and open the next at once."""
    while True:
        try:
            reader, writer = await asyncio.open_connection(HOST, port)
        except OSError:
            await asyncio.sleep(0.01)
            continue
        count[0] += 1
        try:
            await talk(reader, writer)
        except OSError:
            pass
        writer.close()


async def main(port, idle_n, pipelined_n, seconds):
    assert idle_n + pipelined_n <= 500 and seconds <= 60, "bounded: at most 500 connections, 60 s"
    count = [0]
    tasks = [asyncio.create_task(again(port, count, idle)) for _ in range(idle_n)]
    tasks += [asyncio.create_task(again(port, count, pipelined)) for _ in range(pipelined_n)]
    while count[0] < idle_n + pipelined_n:
        await asyncio.sleep(0.01)
    print("ready", flush=True)
    stdin = asyncio.get_running_loop().run_in_executor(None, sys.stdin.read)
    await asyncio.wait([stdin], timeout=seconds)
    print("opened %d" % count[0], flush=True)
    os._exit(0)  # the executor's thread may still wait on stdin


if __name__ == "__main__":
    asyncio.run(main(int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])))

