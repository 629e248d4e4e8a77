#!/usr/bin/env python3
"""Clients of satsim's console for its tests (python3-websockets, Debian's).

It knows nothing of satsim: it reads serverInfo and advertise, checks every channel (cdr encoding, omgidl
schema that its own small IDL parser reads), subscribes, and decodes the Message Data frames' CDR by the
advertised IDL alone, as Foxglove would.

  console_client.py URL --topic T --count N --out FILE     N frames of topic T, decoded, one JSON per line
  console_client.py URL --all --seconds S [--stall-s X]    subscribe to every channel for S seconds
                                                           (--stall-s: read nothing for the first X s)
  console_client.py URL --foreign-origin                   a page connection from another site is refused
  console_client.py URL --page-seek T                      the page's protocol on a recording: it plays, then
                                                           a seek to T gives a reset, the playback at T and
                                                           samples from T on
Exit 0 only if everything the protocol promises held; the reason otherwise.
"""
import argparse
import asyncio
import json
import re
import struct
import sys

import websockets

PRIMITIVES = {
    "boolean": ("?", 1), "octet": ("B", 1), "char": ("c", 1), "int8": ("b", 1), "uint8": ("B", 1),
    "short": ("h", 2), "unsigned short": ("H", 2), "int16": ("h", 2), "uint16": ("H", 2),
    "long": ("i", 4), "unsigned long": ("I", 4), "int32": ("i", 4), "uint32": ("I", 4), "float": ("f", 4),
    "long long": ("q", 8), "unsigned long long": ("Q", 8), "int64": ("q", 8), "uint64": ("Q", 8), "double": ("d", 8),
}


class Idl:
    """The IDL subset of an omgidl schema: modules, enums, structs, primitives, strings, sequences, arrays."""

    def __init__(self, text):
        text = re.sub(r"//[^\n]*", "", text)
        text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
        self.toks = re.findall(r"@?[A-Za-z_][A-Za-z_0-9]*|::|\d+|[{}<>;,\[\]()]", text)
        self.pos = 0
        self.structs, self.enums = {}, {}
        self.scope = []
        while self.pos < len(self.toks):
            self.definition()

    def next(self):
        t = self.toks[self.pos]
        self.pos += 1
        return t

    def expect(self, t):
        got = self.next()
        if got != t:
            raise ValueError(f"IDL: expected {t!r}, got {got!r}")

    def definition(self):
        while self.toks[self.pos].startswith("@"):
            self.annotation()
        kw = self.next()
        if kw == "module":
            self.scope.append(self.next())
            self.expect("{")
            while self.toks[self.pos] != "}":
                self.definition()
            self.expect("}")
            self.expect(";")
            self.scope.pop()
        elif kw == "enum":
            name = self.next()
            self.expect("{")
            values = []
            while True:
                values.append(self.next())
                if self.next() == "}":
                    break
            self.expect(";")
            self.enums["::".join(self.scope + [name])] = values
        elif kw == "struct":
            name = self.next()
            self.expect("{")
            members = []
            while self.toks[self.pos] != "}":
                key = False
                while self.toks[self.pos].startswith("@"):
                    key |= self.annotation() == "@key"
                typ = self.type()
                mname = self.next()
                length = 0
                if self.toks[self.pos] == "[":
                    self.next()
                    length = int(self.next())
                    self.expect("]")
                self.expect(";")
                members.append((mname, typ, length, key))
            self.expect("}")
            self.expect(";")
            self.structs["::".join(self.scope + [name])] = members
        else:
            raise ValueError(f"IDL: unexpected {kw!r}")

    def annotation(self):
        a = self.next()
        if self.pos < len(self.toks) and self.toks[self.pos] == "(":
            while self.next() != ")":
                pass
        return a

    def type(self):
        t = self.next()
        if t == "unsigned":
            t += " " + self.next()
            if t == "unsigned long" and self.toks[self.pos] == "long":
                t += " " + self.next()
            return ("prim", t)
        if t == "long" and self.toks[self.pos] == "long":
            self.next()
            return ("prim", "long long")
        if t == "string":
            bound = 0
            if self.toks[self.pos] == "<":
                self.next()
                bound = int(self.next())
                self.expect(">")
            return ("string", bound)
        if t == "sequence":
            self.expect("<")
            el = self.type()
            bound = 0
            if self.toks[self.pos] == ",":
                self.next()
                bound = int(self.next())
            self.expect(">")
            return ("seq", el, bound)
        while self.toks[self.pos] == "::":
            self.next()
            t += "::" + self.next()
        if t in PRIMITIVES:
            return ("prim", t)
        return ("named", t)

    def resolve(self, name):
        """A named type from the scope of the struct that uses it: the innermost definition first."""
        for table in (self.structs, self.enums):
            if name in table:
                return name
        for full in list(self.structs) + list(self.enums):
            if full.endswith("::" + name):
                return full
        raise ValueError(f"IDL: undefined type {name!r}")


class Cdr:
    def __init__(self, data):
        if len(data) < 4 or data[0] != 0 or data[1] not in (0, 1):
            raise ValueError("not a plain CDR encapsulation")
        self.data, self.pos = data, 4
        self.end = "<" if data[1] == 1 else ">"

    def align(self, n):
        rel = self.pos - 4
        self.pos += (n - rel % n) % n

    def prim(self, name):
        fmt, size = PRIMITIVES[name]
        self.align(size)
        if self.pos + size > len(self.data):
            raise ValueError(f"payload truncated at byte {self.pos}")
        (v,) = struct.unpack_from(self.end + fmt, self.data, self.pos)
        self.pos += size
        return v


def decode(idl, type_name, data):
    cdr = Cdr(data)
    out = {}

    def value(typ, prefix):
        kind = typ[0]
        if kind == "prim":
            out[prefix] = cdr.prim(typ[1])
        elif kind == "string":
            n = cdr.prim("unsigned long")
            s = cdr.data[cdr.pos:cdr.pos + n]
            cdr.pos += n
            out[prefix] = s.rstrip(b"\0").decode()
        elif kind == "seq":
            n = cdr.prim("unsigned long")
            for i in range(n):
                value(typ[1], f"{prefix}[{i}]")
        else:
            full = idl.resolve(typ[1])
            if full in idl.enums:
                out[prefix] = idl.enums[full][cdr.prim("unsigned long")]
            else:
                members(full, prefix + ".")

    def members(full, prefix):
        for name, typ, length, _ in idl.structs[full]:
            if length:
                for i in range(length):
                    value(typ, f"{prefix}{name}[{i}]")
            else:
                value(typ, prefix + name)

    members(type_name, "")
    return out


async def run(args):
    async with websockets.connect(args.url, subprotocols=["foxglove.websocket.v1"], max_size=None,
                                  max_queue=None if not args.stall_s else 16) as ws:
        if ws.subprotocol != "foxglove.websocket.v1":
            raise SystemExit(f"the server chose subprotocol {ws.subprotocol!r}")
        info = json.loads(await ws.recv())
        if info.get("op") != "serverInfo":
            raise SystemExit(f"first message is not serverInfo: {info}")
        channels = {}
        while not channels:
            m = json.loads(await ws.recv())
            if m.get("op") == "advertise":
                for c in m["channels"]:
                    channels[c["id"]] = c
        for c in channels.values():
            if c["encoding"] != "cdr" or c.get("schemaEncoding") != "omgidl" or not c["schema"]:
                raise SystemExit(f"channel {c['topic']}: encoding {c['encoding']}, schemaEncoding "
                                 f"{c.get('schemaEncoding')}: not cdr/omgidl")
            c["idl"] = Idl(c["schema"])
            if c["schemaName"] not in c["idl"].structs:
                raise SystemExit(f"channel {c['topic']}: schemaName {c['schemaName']} is not in its schema")
        print(f"serverInfo {info['name']} capabilities {info['capabilities']}; {len(channels)} channels, every schema "
              f"parsed", flush=True)
        if args.all:
            await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                {"id": i, "channelId": cid} for i, cid in enumerate(channels)]}))
            loop = asyncio.get_running_loop()
            stop = loop.time() + args.seconds
            if args.stall_s:
                await asyncio.sleep(args.stall_s)
            frames = 0
            while loop.time() < stop:
                try:
                    m = await asyncio.wait_for(ws.recv(), timeout=max(0.01, stop - loop.time()))
                except asyncio.TimeoutError:
                    break
                except websockets.exceptions.ConnectionClosed:
                    print("the console closed the connection (its run has ended)", flush=True)
                    break
                if isinstance(m, bytes) and m[0] == 1:
                    frames += 1
            print(f"{frames} message frames", flush=True)
            return
        by_topic = {c["topic"]: c for c in channels.values()}
        if args.topic not in by_topic:
            raise SystemExit(f"topic {args.topic} is not advertised")
        ch = by_topic[args.topic]
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": 42, "channelId": ch["id"]}]}))
        got = 0
        with open(args.out, "w") as out:
            while got < args.count:
                m = await asyncio.wait_for(ws.recv(), timeout=120)
                if not isinstance(m, bytes) or m[0] != 1:
                    continue
                sub, ts = struct.unpack_from("<IQ", m, 1)
                if sub != 42:
                    raise SystemExit(f"a frame for subscription {sub}, not 42")
                values = decode(ch["idl"], ch["schemaName"], m[13:])
                out.write(json.dumps({"timestamp_ns": ts, "values": values}) + "\n")
                got += 1
        print(f"{got} frames of {args.topic} decoded", flush=True)


async def page_seek(args):
    async with websockets.connect(args.url, subprotocols=["satsim.console.v1"], max_size=None) as ws:
        hello = json.loads(await ws.recv())
        if hello.get("op") != "hello" or hello.get("mode") != "recording":
            raise SystemExit(f"first message is not a recording's hello: {hello}")
        t0, t1 = hello["t0_s"], hello["t1_s"]
        print(f"hello: recording of {hello['scenario']}, {t0:.0f}..{t1:.0f} s, {len(hello['topics'])} topics", flush=True)
        if not t0 < args.page_seek < t1:
            raise SystemExit(f"--page-seek {args.page_seek} is outside {t0}..{t1}")
        loop = asyncio.get_running_loop()

        async def until(pred, what, timeout=30):
            stop = loop.time() + timeout
            while loop.time() < stop:
                try:
                    m = json.loads(await asyncio.wait_for(ws.recv(), timeout=max(0.01, stop - loop.time())))
                except asyncio.TimeoutError:
                    break
                if pred(m):
                    return m
            raise SystemExit(f"no {what} within {timeout} s")

        # (The playback may have reached the end: play restarts it; 500 sim s per s leaves time to look.)
        await ws.send(json.dumps({"op": "speed", "x": 500}))
        await ws.send(json.dumps({"op": "play"}))
        first = await until(lambda m: m.get("op") == "status" and m["sim_time_s"] > t0, "status after the start")
        later = await until(lambda m: m.get("op") == "status" and m["sim_time_s"] > first["sim_time_s"], "advancing status")
        print(f"playing: sim time {first['sim_time_s']:.1f} -> {later['sim_time_s']:.1f} s", flush=True)
        await ws.send(json.dumps({"op": "pause"}))
        await until(lambda m: m.get("op") == "playback" and not m["playing"], "paused playback state")
        await ws.send(json.dumps({"op": "seek", "t_s": args.page_seek}))
        reset = await until(lambda m: m.get("op") == "reset", "reset after the seek")
        state = await until(lambda m: m.get("op") == "playback", "playback state after the seek")
        if abs(state["t_s"] - args.page_seek) > 1e-6 or abs(reset["t"] - args.page_seek) > 1e-6:
            raise SystemExit(f"seek to {args.page_seek}: reset at {reset['t']}, playback at {state['t_s']}")
        samples = await until(lambda m: m.get("op") == "samples" and any(i["topic"] == "satsim/plant/truth"
                                                                            for i in m["items"]), "truth after the seek")
        ts = [i["t"] for i in samples["items"] if i["topic"] == "satsim/plant/truth"]
        # Paused at T: the newest truth is the last one before T (within a step of it).
        if not all(args.page_seek - 60 <= t <= args.page_seek for t in ts):
            raise SystemExit(f"after the seek to {args.page_seek} the truth is at {ts}")
        print(f"seek to {args.page_seek}: reset, playback at {state['t_s']}, truth at {ts}", flush=True)


async def foreign_origin(args):
    """The page's subprotocol (which can uplink) from another site's page in the same browser: refused; from
    the console's own origin: accepted."""
    host = args.url.split("//", 1)[1].rstrip("/")
    try:
        async with websockets.connect(args.url, subprotocols=["satsim.console.v1"], origin="http://example.com") as ws:
            await asyncio.wait_for(ws.recv(), timeout=5)
        raise SystemExit("a page connection from origin http://example.com was accepted")
    except (websockets.exceptions.InvalidHandshake, websockets.exceptions.ConnectionClosed) as e:
        print(f"origin http://example.com refused: {type(e).__name__}", flush=True)
    async with websockets.connect(args.url, subprotocols=["satsim.console.v1"], origin=f"http://{host}") as ws:
        hello = json.loads(await asyncio.wait_for(ws.recv(), timeout=5))
        if hello.get("op") != "hello":
            raise SystemExit(f"the console's own origin got {hello}")
        print(f"origin http://{host} accepted", flush=True)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("url")
    p.add_argument("--topic")
    p.add_argument("--count", type=int, default=10)
    p.add_argument("--out")
    p.add_argument("--all", action="store_true")
    p.add_argument("--seconds", type=float, default=10)
    p.add_argument("--stall-s", type=float, default=0)
    p.add_argument("--page-seek", type=float)
    p.add_argument("--foreign-origin", action="store_true")
    args = p.parse_args()
    try:
        if args.foreign_origin:
            asyncio.run(foreign_origin(args))
        else:
            asyncio.run(page_seek(args) if args.page_seek is not None else run(args))
    except (OSError, websockets.exceptions.WebSocketException, ValueError, asyncio.TimeoutError) as e:
        print(f"foxglove_client: {type(e).__name__}: {e}", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
