"""A small blocking client of palletdockd: localize, plan, health."""

import builtins
import collections
import math

import grpc

from palletdock.health.v1 import health_pb2
from palletdock.health.v1 import health_pb2_grpc
from palletdock.request_files import (RequestError, load_request_file,
                                      localize_call_from_request)
from palletdock.v1 import geometry_pb2
from palletdock.v1 import palletdock_service_pb2
from palletdock.v1 import palletdock_service_pb2_grpc
from palletdock.v1 import planning_pb2

_GRPC_SCHEMES = ("unix:", "unix-abstract:", "dns:", "ipv4:", "ipv6:")

Pose = collections.namedtuple("Pose", "x y theta")  # m, m, rad
Posture = collections.namedtuple("Posture", "x y theta kappa")  # m, m, rad, 1/m


class ServerError(RuntimeError):
    """The server answered with an error status; `code` is the grpc.StatusCode."""

    def __init__(self, rpc, code, details):
        super().__init__("%s: %s: %s" % (rpc, code.name, details))
        self.code = code
        self.details = details


class ConnectionError(ServerError, builtins.ConnectionError):
    """No server answered at the address (within the call's deadline)."""


def _call(rpc, method, request, timeout):
    try:
        return method(request, timeout=timeout)
    except grpc.RpcError as e:
        code = e.code()
        if code == grpc.StatusCode.UNAVAILABLE or (
                code == grpc.StatusCode.DEADLINE_EXCEEDED and "connect" in (e.details() or "")):
            raise ConnectionError(rpc, code, "no palletdockd reachable: %s" % e.details()) \
                from None
        raise ServerError(rpc, code, e.details()) from None


class Localization:
    """The answer to one localize request (the formats page's localize result)."""

    def __init__(self, reply):
        self.reply = reply  # the LocalizeReply message
        result = reply.result
        self.accepted = result.accepted
        self.reason = result.reason
        self.pose = Pose(result.pose.x, result.pose.y, result.pose.theta) if self.accepted \
            else None
        self.covariance = list(result.covariance)  # 9 numbers, row-major over (x, y, theta)
        self.match_ratio = result.match_ratio if result.HasField("match_ratio") else None
        self.pallets = [Pose(p.pose.x, p.pose.y, p.pose.theta) for p in result.pallets]
        self.diagnostics = reply.diagnostics

    def __repr__(self):
        if self.accepted:
            return "Localization(accepted, pose=%r, match_ratio=%.3f)" % (self.pose,
                                                                        self.match_ratio)
        return "Localization(rejected: %s)" % self.reason


def _posture(p):
    return Posture(p.x, p.y, p.theta, p.kappa)


class PlannedPath:
    """The answer to a plan: polynomial-curvature segments from `start` to `goal`."""

    def __init__(self, reply):
        self.reply = reply  # the PlanPathReply message
        self.feasible = reply.feasible
        self.reason = reply.reason
        self.method = reply.method
        path = reply.path
        self.start = _posture(path.start)
        self.goal = _posture(path.goal)
        # (a, b, c, d, length): kappa(s) = a + b s + c s^2 + d s^3, s in [0, length].
        self.segments = [tuple(list(s.kappa) + [s.length]) for s in path.segments]
        self.samples = list(path.samples)  # PathSample: s, x, y, theta, kappa, speed
        self.duration = path.duration  # seconds at the planned speeds

    @property
    def length(self):
        return sum(s[4] for s in self.segments)

    def end(self, step=0.001):
        """The posture where the segments end, integrated here from `start`.

        An independent check of the server's samples: Simpson's rule on
        x' = cos(theta), y' = sin(theta), theta' = kappa over steps of about
        `step` metres.
        """
        x, y, theta, kappa = self.start
        for a, b, c, d, length in self.segments:
            n = max(2, int(math.ceil(length / step)))
            n += n % 2
            h = length / n

            def heading(s):
                return theta + a * s + b * s * s / 2 + c * s ** 3 / 3 + d * s ** 4 / 4

            weights = [1 if i in (0, n) else (4 if i % 2 else 2) for i in range(n + 1)]
            x += h / 3 * sum(w * math.cos(heading(i * h)) for i, w in enumerate(weights))
            y += h / 3 * sum(w * math.sin(heading(i * h)) for i, w in enumerate(weights))
            theta = heading(length)
            kappa = a + b * length + c * length ** 2 + d * length ** 3
        return Posture(x, y, math.atan2(math.sin(theta), math.cos(theta)), kappa)

    def __repr__(self):
        if not self.feasible:
            return "PlannedPath(infeasible: %s)" % self.reason
        return "PlannedPath(%.3f m in %d segment(s), goal=%r)" % (self.length,
                                                                len(self.segments), self.goal)


class Client:
    """A connection to one palletdockd.

    `address` is HOST:PORT, [IPV6]:PORT or a gRPC target (unix:PATH, dns:...). Plaintext by default; give `root_certificates`
    (PEM bytes) for TLS, and `certificate_chain` with `private_key` for
    mutual TLS. `timeout` is each call's deadline in seconds.
    """

    def __init__(self, address, timeout=10.0, root_certificates=None, certificate_chain=None,
                 private_key=None, server_name=None):
        host, sep, port = address.rpartition(":")
        # gRPC's own target forms pass as they are, as with palletctl --server.
        if not address.startswith(_GRPC_SCHEMES) and (
                not sep or not host or not port.isdigit() or not 0 < int(port) < 65536):
            raise ValueError("address: '%s' is not HOST:PORT (for example 127.0.0.1:50051)" %
                             address)
        options = [("grpc.ssl_target_name_override", server_name)] if server_name else []
        if root_certificates or certificate_chain:
            credentials = grpc.ssl_channel_credentials(root_certificates, private_key,
                                                       certificate_chain)
            self._channel = grpc.secure_channel(address, credentials, options)
        else:
            self._channel = grpc.insecure_channel(address, options)
        self.address = address
        self.timeout = timeout
        self._palletdock = palletdock_service_pb2_grpc.PalletdockStub(self._channel)
        self._health = health_pb2_grpc.HealthStub(self._channel)

    def close(self):
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def health(self, service=""):
        """"SERVING" or "NOT_SERVING" (draining) for the server ("") or a service name."""
        reply = _call("Health.Check", self._health.Check,
                      health_pb2.HealthCheckRequest(service=service), self.timeout)
        return health_pb2.HealthCheckResponse.ServingStatus.Name(reply.status)

    def localize(self, call):
        """Sends a LocalizeCall (see localize_call_from_request); a Localization."""
        return Localization(_call("Localize", self._palletdock.Localize, call, self.timeout))

    def localize_request(self, request, base_dir=".", seed=None, range_sigma=None):
        """Localizes a request dict in the request file format."""
        return self.localize(localize_call_from_request(request, base_dir, seed, range_sigma))

    def localize_file(self, path, seed=None, range_sigma=None):
        """Localizes one request file, as `palletctl localize --server` does."""
        return self.localize(load_request_file(path, seed, range_sigma))

    def plan(self, goal=None, pallet=None, start=(0.0, 0.0, 0.0, 0.0), sample_step=None,
             standoff=None, final_approach_length=None, max_curvature=None,
             max_curvature_rate=None):
        """Plans from `start` to a goal Posture, or to the fork-entry posture of a pallet Pose.

        Give exactly one of `goal` (x, y, theta, kappa) and `pallet` (x, y,
        theta, the pallet frame's pose in the start's frame). Unset options
        take the server's defaults. An infeasible goal is a PlannedPath with
        feasible False and a reason, not an exception.
        """
        if (goal is None) == (pallet is None):
            raise RequestError("give exactly one of goal and pallet")
        call = palletdock_service_pb2.PlanPathCall()
        call.start.CopyFrom(planning_pb2.Posture(**Posture(*start)._asdict()))
        if goal is not None:
            call.goal.CopyFrom(planning_pb2.Posture(**Posture(*goal)._asdict()))
        else:
            call.pallet.CopyFrom(geometry_pb2.Pose2D(**Pose(*pallet)._asdict()))
        for name, value in (("sample_step", sample_step), ("standoff", standoff),
                            ("final_approach_length", final_approach_length)):
            if value is not None:
                setattr(call, name, value)
        if max_curvature is not None:
            call.vehicle.max_curvature = max_curvature
        if max_curvature_rate is not None:
            call.vehicle.max_curvature_rate = max_curvature_rate
        return PlannedPath(_call("PlanPath", self._palletdock.PlanPath, call, self.timeout))


__all__ = ["Client", "ConnectionError", "Localization", "PlannedPath", "Pose", "Posture",
           "RequestError", "ServerError"]
