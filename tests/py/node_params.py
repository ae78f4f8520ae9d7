"""A remote rclpy parameter client of the contour_grouping node.

Usage: python node_params.py NODE_FQN REQUESTS.json OUT.json

REQUESTS.json: a list of steps, run in order:
  {"list": true} or {"list": [prefix...]} -> {"names": [...]}
  {"get": ["a", "b"]}                    -> {"values": {"a": value or null}}
  {"set": {"name": value}}               -> {"results": {"name": [successful, reason]}}
A value is JSON: bool, int, float, string, or a list of one of them.
OUT.json: the list of results, one per step.
"""

import json
import sys

import rclpy
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient


def call(node, future):
    rclpy.spin_until_future_complete(node, future, timeout_sec=30)
    if not future.done():
        print("peer: parameter service call timed out", file=sys.stderr)
        sys.exit(3)
    return future.result()


def main():
    fqn, requests, out = sys.argv[1], json.load(open(sys.argv[2])), sys.argv[3]
    rclpy.init()
    node = rclpy.create_node("cg_param_peer")
    client = AsyncParameterClient(node, fqn)
    if not client.wait_for_services(timeout_sec=60):
        print(f"peer: parameter services of {fqn} not found", file=sys.stderr)
        sys.exit(2)
    results = []
    for step in requests:
        if "list" in step:
            prefixes = step["list"] if isinstance(step["list"], list) else None
            r = call(node, client.list_parameters(prefixes=prefixes))
            results.append({"names": sorted(r.result.names)})
        elif "get" in step:
            r = call(node, client.get_parameters(step["get"]))
            values = [parameter_value_to_python(v) for v in r.values]
            values = [list(v) if isinstance(v, (list, tuple)) or hasattr(v, "tolist") else v
                      for v in values]
            results.append({"values": dict(zip(step["get"], values))})
        elif "set" in step:
            params = [Parameter(k, value=v) for k, v in step["set"].items()]
            r = call(node, client.set_parameters(params))
            results.append({"results": {p.name: [res.successful, res.reason]
                                        for p, res in zip(params, r.results)}})
    json.dump(results, open(out, "w"))
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
