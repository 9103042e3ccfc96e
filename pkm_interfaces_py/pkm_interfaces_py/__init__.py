"""Wire contract of the pkm graph: topic names, QoS profiles, message <-> numpy conversions.

The only package that knows message layouts. Every type is from common_interfaces, so any
ROS tool reads the topics and bags.
"""
