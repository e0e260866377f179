"""Python client of palletdockd, for warehouse-management (WMS) integrations.

    import palletdock
    with palletdock.Client("127.0.0.1:50051") as server:
        print(server.health())                      # "SERVING"
        found = server.localize_file("scene.json")  # a docs/formats.md request file
        if found.accepted:
            plan = server.plan(pallet=found.pose)   # path to the fork-entry posture
            print(plan.length, plan.end())

Units are SI: metres, radians, seconds; frames as the project's formats page.
The message classes generated from the proto files are importable as
``palletdock.v1.<name>_pb2``; the client needs only python3-grpcio and
python3-protobuf (Debian's, which match the build's protoc and
grpc_python_plugin).
"""

from palletdock.client import (Client, ConnectionError, Localization, PlannedPath, Pose,
                               Posture, RequestError, ServerError)
from palletdock.request_files import (load_request_file, localize_call_from_request,
                                      request_from_ros_message, request_from_ros_scans)

__all__ = [
    "Client", "ConnectionError", "Localization", "PlannedPath", "Pose", "Posture",
    "RequestError", "ServerError", "load_request_file", "localize_call_from_request",
    "request_from_ros_message", "request_from_ros_scans",
]
