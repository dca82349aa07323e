"""Another node with the node's fully qualified name in the graph (issue 10 item 5): the real
pta_walker against a second node of the same name, made by rclpy or by a second pta_walker, on
the test's own domain over loopback.

The truth the node is held against comes from outside it: the other participant's GUID prefix
from rclpy's graph (the first 12 bytes of its endpoints' gids), the process id from
os.getpid() (Fast DDS writes its low 16 bits into its GUID prefixes), the host addresses by
binding a socket to them (only this machine's own addresses can be bound), the node names from
rclpy's graph.

Two walkers are started one after the other, the second once rclpy's graph knows the first:
two RustDDS participants that start within the same ~100 ms leave rclpy's graph without their
node-level endpoints (/rosout, parameters, ros_discovery_info) and hence without their node
names, for good (reproduced with the walker of 7a57285 as well; one walker, or two started
1.5 s apart, are always found within 0.3 s). That is a discovery defect between RustDDS and
Fast DDS, not what these tests are about: they test a name clash between running nodes.

Every wait is for a condition, bounded. The "no error" control waits until the node's
diagnostics show that it has taken in the other participants' announcements
(`other_nodes_in_graph`), and then shows that an actual duplicate is reported.
"""
import os
import socket



NODE = "pta_walker"
FQN = f"/{NODE}"
STATUS = f"{FQN}: node name"
LOG_INFO, LOG_ERROR = 20, 40
DIAG_OK, DIAG_ERROR = 0, 2
START_TIMEOUT = 15.0     # process start + DDS discovery
# Two walkers and this test's node finding each other: SPDP announcements come every few seconds,
# and a loaded 2-core run (the suite's own simulations beside it) took more than 15 s.
GRAPH_TIMEOUT = 30.0
DETECT_TIMEOUT = 10.0    # an announcement reaches the node, the next 1 Hz diagnostics


def qos():
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    deep = QoSProfile(depth=2000, reliability=ReliabilityPolicy.RELIABLE)
    rosout = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)
    return deep, rosout


def level(status) -> int:
    return status.level[0] if isinstance(status.level, bytes) else int(status.level)


def kv(status) -> dict:
    return {v.key: v.value for v in status.values}


def prefix_of(gid) -> str:
    """A gid's participant GUID prefix in the node's notation (01.0f.aa....)."""
    return ".".join(f"{b:02x}" for b in bytes(gid)[:12])


def statuses(diags, name=STATUS):
    """Every `name` status received so far, in order."""
    return [s for arr in list(diags) for s in arr.status if s.name == name]


def last_status(diags, name=STATUS):
    found = statuses(diags, name)
    return found[-1] if found else None


def describe_diags(diags, name=STATUS):
    s = last_status(diags, name)
    return "no status yet" if s is None else f"level {level(s)} '{s.message}' {kv(s)}"


def logs_text(logs):
    return "\n".join(f"[{m.level}] {m.name}: {m.msg}" for m in list(logs)[-20:])


def is_local_address(addr: str) -> bool:
    """True if `addr` is one of this machine's addresses (a socket can be bound to it)."""
    family = socket.AF_INET6 if ":" in addr else socket.AF_INET
    with socket.socket(family, socket.SOCK_DGRAM) as s:
        try:
            s.bind((addr, 0))
        except OSError:
            return False
    return True


def graph_text(ros) -> str:
    """What rclpy's graph holds: the node names, and who publishes /joint_trajectory and
    /rosout (endpoints come from DDS discovery, node names from `ros_discovery_info`)."""
    lines = [f"nodes: {sorted(ros.node.get_node_names_and_namespaces())}"]
    for topic in ("/joint_trajectory", "/rosout"):
        lines.append(f"{topic} publishers: " + ", ".join(
            sorted(f"{i.node_namespace}/{i.node_name} [{prefix_of(i.endpoint_gid)}]"
                   for i in ros.node.get_publishers_info_by_topic(topic))))
    return "\n".join(lines)


def start_walker(node_process, *args):
    return node_process("--ros-args", *args, name=NODE)


def participant_of_node(ros, topic, node_name, namespace="/", exclude=()):
    """GUID prefixes of the participants whose node `namespace/node_name` publishes `topic`
    (rclpy's graph), without those in `exclude`."""
    infos = ros.node.get_publishers_info_by_topic(topic)
    return sorted({prefix_of(i.endpoint_gid) for i in infos
                   if i.node_name == node_name and i.node_namespace == namespace}
                  - set(exclude))


def test_rclpy_node_with_the_same_name_is_an_error_until_it_goes(ros, node_process):
    """(a) A second /pta_walker made by rclpy in the same domain: an ERROR on /rosout naming the
    other participant, repeated while it lasts, and an ERROR `node name` status in /diagnostics
    with its GUID prefix, pid and host; once that node is destroyed, an INFO and the status is OK."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rcl_interfaces.msg import Log
    from std_msgs.msg import String
    deep, rosout = qos()
    logs = ros.collect(Log, "/rosout", rosout)
    diags = ros.collect(DiagnosticArray, "/diagnostics", deep)
    start_walker(node_process)
    # positive control first: the status exists and is OK while the name is unique
    ros.wait_for(lambda: (s := last_status(diags)) is not None and level(s) == DIAG_OK,
                 START_TIMEOUT, what=f"an OK '{STATUS}' status",
                 detail=lambda: describe_diags(diags))
    assert last_status(diags).message == f"no other node named {FQN}"

    peer = ros.add_peer(NODE)
    probe = peer.node.create_publisher(String, "duplicate_probe", 10)
    found = ros.wait_for(lambda: participant_of_node(ros, "/duplicate_probe", NODE), 10.0,
                         what="the duplicate's publisher in rclpy's graph")
    assert len(found) == 1
    other = found[0]
    assert other.startswith("01.0f."), other     # rclpy's participant is Fast DDS

    def error_line(still=False):
        return [m for m in list(logs) if m.name == NODE and m.level == LOG_ERROR
                and f"another node named {FQN} is in the ROS graph" in m.msg
                and other in m.msg and (("still there after" in m.msg) == still)]

    ros.wait_for(error_line, DETECT_TIMEOUT, what="the ERROR line naming the duplicate",
                 detail=lambda: logs_text(logs))
    first = error_line()[0]
    assert "(eProsima Fast DDS, host " in first.msg, first.msg
    assert "-r __node:=" in first.msg, first.msg
    ros.wait_for(lambda: (s := last_status(diags)) is not None and level(s) == DIAG_ERROR,
                 DETECT_TIMEOUT, what=f"an ERROR '{STATUS}' status",
                 detail=lambda: describe_diags(diags))
    err = kv(last_status(diags))
    assert err["duplicates"] == "1"
    assert err["duplicate.0.participant"] == other
    assert err["duplicate.0.vendor"] == "eProsima Fast DDS"
    assert err["duplicate.0.pid_low16"] == str(os.getpid() & 0xFFFF)
    hosts = err["duplicate.0.host"].split(", ")       # this machine: the peer is in this process
    assert hosts and all(is_local_address(h) for h in hosts), hosts
    assert f"host {err['duplicate.0.host']}" in first.msg, first.msg
    # repeated while it lasts (every 5 s), not once per status (1 Hz) or per tick
    ros.wait_for(lambda: error_line(still=True), 15.0, what="the ERROR repeated",
                 detail=lambda: logs_text(logs))
    errors = error_line() + error_line(still=True)
    n_status = len([s for s in statuses(diags) if level(s) == DIAG_ERROR])
    assert len(errors) < n_status, (len(errors), n_status)

    probe.destroy()
    peer.node.destroy_node()      # its context (participant) stays: a new announcement
    mark = len(list(diags))
    ros.wait_for(lambda: any(m.level == LOG_INFO and m.name == NODE
                             and f"the other node named {FQN} has left the ROS graph" in m.msg
                             and other in m.msg for m in list(logs)),
                 DETECT_TIMEOUT, what="the INFO line that it left",
                 detail=lambda: logs_text(logs))
    ros.wait_for(lambda: (s := last_status(list(diags)[mark:])) is not None
                 and level(s) == DIAG_OK, DETECT_TIMEOUT, what=f"'{STATUS}' OK again",
                 detail=lambda: describe_diags(diags))
    ok = kv(last_status(diags))
    assert ok["duplicates"] == "0" and ok["duplicates_seen_total"] == "1"


def test_two_walkers_with_the_same_name_both_report(ros, node_process):
    """(b) Two pta_walker processes named /pta_walker: each logs the ERROR naming the other's
    participant; when one stops, the other says it left and is OK again, and the one that
    stopped counts it in its shutdown line."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rcl_interfaces.msg import Log
    deep, rosout = qos()
    logs = ros.collect(Log, "/rosout", rosout)
    diags = ros.collect(DiagnosticArray, "/diagnostics", deep)
    a = start_walker(node_process)
    ros.wait_for(lambda: len(participant_of_node(ros, "/joint_trajectory", NODE)) == 1,
                 START_TIMEOUT, what="the first /pta_walker in rclpy's graph",
                 detail=lambda: graph_text(ros))
    b = start_walker(node_process)
    # the two participants, from rclpy's graph: both publish /joint_trajectory as /pta_walker
    both = ros.wait_for(lambda: (p := participant_of_node(ros, "/joint_trajectory", NODE))
                        and len(p) == 2 and p, START_TIMEOUT,
                        what="two /pta_walker publishers of /joint_trajectory",
                        detail=lambda: graph_text(ros))
    assert all(p.startswith("01.12.") for p in both), both   # RustDDS
    pattern = rf"\[ERROR\] .*another node named {FQN} is in the ROS graph: DDS participant ([0-9a-f.]+)"
    named_by_a = a.wait_for_output(pattern, DETECT_TIMEOUT, stream="stderr", ros=ros).group(1)
    named_by_b = b.wait_for_output(pattern, DETECT_TIMEOUT, stream="stderr", ros=ros).group(1)
    assert named_by_a != named_by_b and {named_by_a, named_by_b} == set(both)
    # /diagnostics: each one's status is ERROR and names the other participant
    ros.wait_for(lambda: {kv(s).get("duplicate.0.participant") for s in statuses(diags)
                          if level(s) == DIAG_ERROR} >= set(both),
                 DETECT_TIMEOUT, what="ERROR statuses naming both participants",
                 detail=lambda: describe_diags(diags))
    assert sum(1 for m in list(logs) if m.level == LOG_ERROR
               and "another node named" in m.msg) >= 2

    assert b.stop() == 0
    b.wait_for_output(r"shutting down on SIGTERM: .* 1 other nodes with this name seen",
                      5.0, stream="stderr")
    a.wait_for_output(rf"\[INFO\] .*the other node named {FQN} has left the ROS graph: "
                      rf"DDS participant {named_by_a}", DETECT_TIMEOUT, stream="stderr", ros=ros)
    mark = len(list(diags))
    ros.wait_for(lambda: (s := last_status(list(diags)[mark:])) is not None
                 and level(s) == DIAG_OK, DETECT_TIMEOUT, what="a's status OK again",
                 detail=lambda: describe_diags(diags))


def test_other_names_and_namespaces_are_no_error(ros, node_process):
    """(c) /robot1/pta_walker (rclpy), /pta_walker_2 (a second walker) and the test's own node
    are no duplicates of /pta_walker: its status stays OK and it logs no ERROR once it has taken
    in all of them; then a real duplicate in the same participant is reported (the control)."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rcl_interfaces.msg import Log
    deep, rosout = qos()
    logs = ros.collect(Log, "/rosout", rosout)
    diags = ros.collect(DiagnosticArray, "/diagnostics", deep)
    other_ns = rclpy.create_node(NODE, namespace="/robot1", context=ros.context)
    ros.executor.add_node(other_ns)
    try:
        start_walker(node_process)
        ros.wait_for(lambda: ("pta_walker", "/") in ros.node.get_node_names_and_namespaces(),
                     GRAPH_TIMEOUT, what="the first walker in the graph",
                     detail=lambda: graph_text(ros))
        start_walker(node_process, "-r", "__node:=pta_walker_2")
        ros.wait_for(lambda: ("pta_walker_2", "/") in ros.node.get_node_names_and_namespaces()
                     and ("pta_walker", "/") in ros.node.get_node_names_and_namespaces(),
                     GRAPH_TIMEOUT, what="both walkers in the graph",
                     detail=lambda: graph_text(ros))
        # the walker has taken in the others: the test's node, /robot1/pta_walker, /pta_walker_2
        ros.wait_for(lambda: (s := last_status(diags)) is not None
                     and int(kv(s)["other_nodes_in_graph"]) >= 3, DETECT_TIMEOUT,
                     what="/pta_walker knowing the three other nodes",
                     detail=lambda: describe_diags(diags))
        mine = statuses(diags)
        assert mine and all(level(s) == DIAG_OK for s in mine), [s.message for s in mine]
        assert all(level(s) == DIAG_OK for s in statuses(diags, "/pta_walker_2: node name"))
        assert not [m.msg for m in list(logs) if m.level >= LOG_ERROR], logs_text(logs)

        # the control: the same participant now also has a /pta_walker
        dup = rclpy.create_node(NODE, context=ros.context)
        ros.executor.add_node(dup)
        try:
            ros.wait_for(lambda: (s := last_status(diags)) is not None
                         and level(s) == DIAG_ERROR, DETECT_TIMEOUT,
                         what="the duplicate reported", detail=lambda: describe_diags(diags))
            assert all(level(s) == DIAG_OK
                       for s in statuses(diags, "/pta_walker_2: node name"))
        finally:
            ros.executor.remove_node(dup)
            dup.destroy_node()
    finally:
        ros.executor.remove_node(other_ns)
        other_ns.destroy_node()
