"""Localize request files (the JSON of the project's formats page) as protobuf messages."""

import json
import math
import os

from google.protobuf import json_format

from palletdock.v1 import palletdock_service_pb2

# Lists whose null entries are no-return beams (ROS tools write a float inf
# or NaN as null). Dropping them would shift every later beam's angle.
_BEAM_LISTS = ("ranges", "intensities")

# The fields of a rosbridge envelope ({"op": "publish", "topic": ..., "msg": ...}).
_ENVELOPE_KEYS = {"op", "topic", "msg", "id", "type"}


class RequestError(ValueError):
    """A request file or value that cannot be sent; the message names the file and field."""


def _json_number(value):
    # Protobuf's JSON mapping spells non-finite doubles as strings.
    if isinstance(value, float) and not math.isfinite(value):
        return "NaN" if math.isnan(value) else ("Infinity" if value > 0 else "-Infinity")
    return value


def _protobuf_json(value, key=None):
    """`value` with non-finite floats quoted and beam-list nulls as "NaN"."""
    if isinstance(value, dict):
        return {k: _protobuf_json(v, k) for k, v in value.items()}
    if isinstance(value, list):
        if key in _BEAM_LISTS:
            return ["NaN" if v is None else _json_number(v) for v in value]
        return [_protobuf_json(v) for v in value]
    return _json_number(value)


def _unwrap_ros(scan):
    # A scan copied from rosbridge's output with its envelope still on.
    if (isinstance(scan, dict) and isinstance(scan.get("msg"), dict)
            and set(scan) <= _ENVELOPE_KEYS):
        return scan["msg"]
    return scan


def _is_laser_scan(message):
    return (isinstance(message, dict) and "ranges" in message and "scans" not in message
            and ("angle_min" in message or "angleMin" in message))


def request_from_ros_message(message):
    """The request a file stands for when it is a ROS message, as palletctl reads it.

    A bare sensor_msgs/LaserScan (rosbridge's JSON of it, or
    message_to_ordereddict's), or one in a rosbridge envelope {"op":
    "publish", "msg": {...}}, is a one-scan request without a prior (the
    pallet is detected); a request's scans may be envelopes too. Anything
    else is returned as it is.
    """
    message = _unwrap_ros(message)
    if _is_laser_scan(message):
        return {"scans": [message]}
    if isinstance(message, dict) and isinstance(message.get("scans"), list):
        message = dict(message, scans=[_unwrap_ros(s) for s in message["scans"]])
    return message


def request_from_ros_scans(scans, prior=None, search=None, model=None):
    """A request dict from sensor_msgs/LaserScan messages as dicts.

    `scans` are what rosbridge prints (with or without its {"op": "publish",
    "msg": ...} envelope) or rosidl_runtime_py.message_to_ordereddict(msg)
    gives in a ROS 2 node. `prior` is a Pose or (x, y, theta) in the scan's
    frame, `search` a dict with "radius" (m) and/or "angle" (rad).
    """
    request = {"scans": [dict(_unwrap_ros(s)) for s in scans]}
    if prior is not None:
        x, y, theta = prior
        request["prior"] = {"x": x, "y": y, "theta": theta}
    if search is not None:
        request["search"] = dict(search)
    if model is not None:
        request["model"] = model
    return request


def localize_call_from_request(request, base_dir=".", seed=None, range_sigma=None):
    """A LocalizeCall from a request dict, as `palletctl localize --server` sends it.

    A model that names a file (it ends in .json or contains a '/') is read
    relative to `base_dir` and sent inline, because the server never opens
    files a caller names.
    """
    request = _protobuf_json(request_from_ros_message(request))
    call = palletdock_service_pb2.LocalizeCall()
    model = request.get("model")
    if isinstance(model, str) and (model.endswith(".json") or "/" in model):
        path = os.path.join(base_dir, model)
        try:
            with open(path) as f:
                json_format.Parse(f.read(), call.model_definition)
        except (OSError, json_format.ParseError) as e:
            raise RequestError("model: %s: %s" % (path, e)) from None
        del request["model"]
    try:
        json_format.ParseDict(request, call.request)
    except json_format.ParseError as e:
        raise RequestError(str(e)) from None
    if seed is not None:
        call.seed = seed
    if range_sigma is not None:
        call.range_sigma = range_sigma
    return call


def load_request_file(path, seed=None, range_sigma=None):
    """Reads a localize request file into a LocalizeCall; RequestError names the file."""
    try:
        with open(path) as f:
            request = json.load(f)
    except OSError as e:
        raise RequestError("%s: %s" % (path, e.strerror)) from None
    except ValueError as e:
        raise RequestError("%s: malformed JSON: %s" % (path, e)) from None
    if not isinstance(request, dict):
        raise RequestError("%s: malformed JSON: the top level must be an object {...}" % path)
    try:
        return localize_call_from_request(request, os.path.dirname(path) or ".", seed,
                                          range_sigma)
    except RequestError as e:
        raise RequestError("%s: %s" % (path, e)) from None


__all__ = ["RequestError", "request_from_ros_scans", "request_from_ros_message",
           "localize_call_from_request", "load_request_file"]
