"""Wire formats and shared settings: message dataclasses, MAVLink and zenoh codecs and
transports, key expressions, ids, ports, and the strict parameter loader."""
