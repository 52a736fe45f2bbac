#!/usr/bin/env python3
"""Drive an mhg-server from Python: list the hierarchy, freeze a node, print frames.

Stubs come from proto/mhg/v1/motion.proto through Debian's protoc and grpc_python_plugin
(the build writes them to build/python; see tools/python/README.md):

    PYTHONPATH=build/python python3 tools/python/mhg_example.py --server 127.0.0.1:50051
"""
import argparse
import collections
import json
import os
import struct
import sys

import grpc

from mhg.v1 import motion_pb2, motion_pb2_grpc

EDGES = {motion_pb2.EDGE_TYPE_ROOT: "root", motion_pb2.EDGE_TYPE_UC: "uc",
         motion_pb2.EDGE_TYPE_RC: "rc", motion_pb2.EDGE_TYPE_NC: "nc"}


def decode_globals(frame):
    """Per node (q[w,x,y,z], t[x,y,z]) from the packed float32 global transforms."""
    values = struct.unpack("<%df" % (7 * frame.node_count), getattr(frame, "global"))  # "global" is a Python keyword
    return [(values[7 * i:7 * i + 4], values[7 * i + 4:7 * i + 7]) for i in range(frame.node_count)]


def read_file(path, what):
    try:
        with open(path, "rb") as f:
            return f.read()
    except OSError as error:
        sys.exit("mhg_example: %s: cannot read the %s (%s)" % (path, what, error.strerror))


def open_channel(args):
    """A channel with TLS when --tls-ca is given, and the token on every call."""
    token = os.environ.get("MHG_TOKEN", "").strip()
    if args.token_file:
        token = read_file(args.token_file, "token file").decode("ascii", "replace").splitlines()[0:1]
        token = token[0].strip() if token else ""
        if not token:
            sys.exit("mhg_example: %s: the token is empty" % args.token_file)
    if not args.tls_ca:
        if args.tls_cert or args.tls_key:
            sys.exit("mhg_example: a client certificate needs the server's CA (--tls-ca)")
        channel = grpc.insecure_channel(args.server)
    else:
        if bool(args.tls_cert) != bool(args.tls_key):
            sys.exit("mhg_example: --tls-cert and --tls-key go together")
        credentials = grpc.ssl_channel_credentials(
            root_certificates=read_file(args.tls_ca, "CA"),
            private_key=read_file(args.tls_key, "private key") if args.tls_key else None,
            certificate_chain=read_file(args.tls_cert, "client certificate") if args.tls_cert else None)
        options = [("grpc.ssl_target_name_override", args.tls_server_name)] if args.tls_server_name else []
        channel = grpc.secure_channel(args.server, credentials, options)
    if token:
        header = ("authorization", "Bearer " + token)
        channel = grpc.intercept_channel(channel, BearerToken(header))
    return channel


class _CallDetails(collections.namedtuple("_CallDetails", ("method", "timeout", "metadata", "credentials",
                                                            "wait_for_ready", "compression")),
                   grpc.ClientCallDetails):
    pass


class BearerToken(grpc.UnaryUnaryClientInterceptor, grpc.StreamStreamClientInterceptor,
                  grpc.UnaryStreamClientInterceptor, grpc.StreamUnaryClientInterceptor):
    """Adds the authorization header to every call."""

    def __init__(self, header):
        self.header = header

    def _with_token(self, d):
        return _CallDetails(d.method, d.timeout, list(d.metadata or []) + [self.header], d.credentials,
                            getattr(d, "wait_for_ready", None), getattr(d, "compression", None))

    def intercept_unary_unary(self, continuation, details, request):
        return continuation(self._with_token(details), request)

    def intercept_unary_stream(self, continuation, details, request):
        return continuation(self._with_token(details), request)

    def intercept_stream_unary(self, continuation, details, requests):
        return continuation(self._with_token(details), requests)

    def intercept_stream_stream(self, continuation, details, requests):
        return continuation(self._with_token(details), requests)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--server", default="127.0.0.1:50051", help="mhg-server address HOST:PORT")
    parser.add_argument("--node", type=int, default=None, help="node to freeze (default: the deepest rc node)")
    parser.add_argument("--frames", type=int, default=5, help="frames to print")
    parser.add_argument("--rate", type=float, default=30.0, help="push rate in Hz")
    parser.add_argument("--tls-ca", help="PEM file of the CA that signed the server's certificate: connect with TLS")
    parser.add_argument("--tls-cert", help="PEM client certificate (mutual TLS)")
    parser.add_argument("--tls-key", help="PEM private key of --tls-cert")
    parser.add_argument("--tls-server-name", help="name the server's certificate carries, if not the --server host")
    parser.add_argument("--token-file", help="file whose first line is the access token (else $MHG_TOKEN)")
    args = parser.parse_args()

    channel = open_channel(args)
    try:
        grpc.channel_ready_future(channel).result(timeout=10)
    except grpc.FutureTimeoutError:
        sys.exit("mhg_example: cannot reach mhg-server at %s" % args.server)
    stub = motion_pb2_grpc.MotionServiceStub(channel)

    hierarchy = stub.GetHierarchy(motion_pb2.HierarchyRequest(), timeout=10)
    info = hierarchy.info
    print("scene %s: %d Gaussians, %d nodes, %d layers" % (info.name, info.gaussians, info.nodes, info.layers))
    for node in hierarchy.nodes:
        print("  %s%s [%s] id %d, %d Gaussians" % ("  " * node.layer, node.name, EDGES[node.edge], node.id,
                                                  node.gaussians))

    node = args.node
    if node is None:
        node = max((n for n in hierarchy.nodes if n.edge == motion_pb2.EDGE_TYPE_RC), key=lambda n: n.layer).id
    try:
        reply = stub.Freeze(motion_pb2.FreezeRequest(node=node, mode=motion_pb2.FREEZE_MODE_REST), timeout=5)
    except grpc.RpcError as error:
        sys.exit("mhg_example: freeze refused: %s: %s" % (error.code().name, error.details()))
    print("froze node %d: state version %d" % (node, reply.version))

    def requests():
        yield motion_pb2.MotionRequest(subscribe=motion_pb2.Subscribe(rate_hz=args.rate))

    frames = []
    stream = stub.StreamMotion(requests())
    for frame in stream:
        q, t = decode_globals(frame)[node]
        print("frame seq %d  time %.4f  version %d  node %d q [%.4f %.4f %.4f %.4f] t [%.4f %.4f %.4f]" % (
            frame.seq, frame.time, frame.version, node, *q, *t))
        frames.append(frame.version)
        if len(frames) >= args.frames and frame.version >= reply.version:
            break
    stream.cancel()

    unfrozen = stub.Freeze(motion_pb2.FreezeRequest(node=node, mode=motion_pb2.FREEZE_MODE_NONE), timeout=5)
    print(json.dumps({"node": node, "freeze_version": reply.version, "unfreeze_version": unfrozen.version,
                      "frames": len(frames), "last_frame_version": frames[-1]}))


if __name__ == "__main__":
    main()
