"""transfer_manager (rospy): the building changed — transfer the served planner onto the new map.

Service ``~update_map`` (lifelong_nav/UpdateMap, docs/ros_api.md): the new map is a map name under the package's
``maps/`` (``map_name``: no ``/``, no ``..``; nothing else is read) or a whole map as YAML text (``yaml_text``,
checked by the map loader's strict rules and stored under ``~map_dir``) — see map_update.py. The manager computes
β₀ against the served map, runs the β-decay transfer through the planner's ``dqn_planner/train`` action with the
options of config/transfer_manager.yaml, and answers β₀, the new model's test success and whether the planner
swapped it in (only when it reaches the planner's swap floor, docs/ros_api.md "Swap rule"). Every change leaves a
folder under ``~history_dir`` (map_update.write_record). ``~status`` (std_msgs/String, latched) says what the
manager is doing. A second request while one runs is refused; a bad request changes nothing: a stored map is never
overwritten (map_update.stored_map_name) and one this request added is removed when the change fails.

Atomic records (docs/ros_api.md): the history and map folders are checked writable before the change starts, a
``pending.json`` marks the change while it runs, and a manager killed mid-change writes the record of what happened
(from the planner's served map) at its next start.
"""

import datetime
import os
import re
import threading
import time

from lifelong_nav.map_update import (UpdateRefused, check_writable, clear_pending, map_for_request, options_for_change,
                                     recover_pending, write_pending, write_record)

NAME = "transfer_manager"


class TransferManager(object):
    def __init__(self):
        import actionlib
        import rospy
        from lifelong_nav.msg import TrainAction
        from lifelong_nav.srv import UpdateMap
        from std_msgs.msg import String
        self.rospy = rospy
        # Alone (no launch file setting them) it uses the package's maps and the planner's default state folder.
        state_dir = os.path.join(os.environ.get("ROS_HOME", os.path.expanduser("~/.ros")), "lifelong_nav")
        self.maps_dir = rospy.get_param("~maps_dir", "")
        if not self.maps_dir:
            import rospkg
            self.maps_dir = os.path.join(rospkg.RosPack().get_path("lifelong_nav"), "maps")
        self.map_dir = os.path.expanduser(rospy.get_param("~map_dir", os.path.join(state_dir, "maps")))
        self.history_dir = os.path.expanduser(rospy.get_param("~history_dir", os.path.join(state_dir, "history")))
        self.planner = rospy.get_param("~planner", "/dqn_planner")
        from lifelong_nav import _core
        self.profile = rospy.get_param("~profile", _core.SERVED_PROFILE)
        self.variant = rospy.get_param("~variant", "beta-decay")
        self.episodes = int(rospy.get_param("~episodes", 0))
        self.seed = int(rospy.get_param("~seed", 0))
        self.options = [str(o) for o in rospy.get_param("~options", [])]
        # Added for a labelled change (the planner's blocked or reopened corridor) of a map of at least
        # ~change_options_min_states states: a small edit of a large served map is fine-tuned at a lower learning
        # rate (docs/lifelong.md, "Transfer at scale").
        # Both are read again at every change, so `rosparam set` changes them on a running manager; read here too, so
        # that a bad value stops the start.
        self._change_rule()
        self.max_yaml_bytes = int(rospy.get_param("~max_yaml_bytes", 1048576))
        self.train_timeout = float(rospy.get_param("~train_timeout", 3600.0))
        for name, value in (("~episodes", self.episodes), ("~seed", self.seed)):
            if value < 0:
                raise ValueError("%s must be >= 0" % name)
        for what, folder in (("~history_dir", self.history_dir), ("~map_dir", self.map_dir)):
            try:
                check_writable(folder, what)
            except UpdateRefused as e:
                raise ValueError("%s; set state_dir:= (stack.launch) to a writable folder" % e)
        self.lock = threading.Lock()
        self.served_map = None
        self.status_pub = rospy.Publisher("~status", String, queue_size=1, latch=True)
        rospy.Subscriber(self.planner + "/served_map", String, self._on_served, queue_size=1)
        self.train = actionlib.SimpleActionClient(self.planner + "/train", TrainAction)
        self.status("idle: waiting for %s/train" % self.planner)
        self.service = rospy.Service("~update_map", UpdateMap, self.update_map)
        self.status("idle")

    def status(self, text):
        from std_msgs.msg import String
        self.rospy.loginfo("%s: %s", NAME, text)
        self.status_pub.publish(String(data=text))

    def _on_served(self, msg):
        self.served_map = msg.data
        if self.lock.acquire(False):  # not while a change runs: that change writes its own record
            try:
                folder = recover_pending(self.history_dir, msg.data)
                if folder:
                    self.rospy.logwarn("%s: an earlier change was interrupted; its record is %s", NAME, folder)
            except Exception as e:  # noqa: BLE001 -- a callback must not die; the marker stays for the next start
                self.rospy.logerr("%s: cannot record the interrupted change: %s", NAME, e)
            finally:
                self.lock.release()

    def update_map(self, req):
        from lifelong_nav.srv import UpdateMapResponse
        if not self.lock.acquire(False):
            return UpdateMapResponse(success=False, message="refused: another update_map is running (see %s)"
                                     % self.status_pub.resolved_name)
        try:
            return self._update(req)
        except UpdateRefused as e:
            self.status("idle (refused: %s)" % e)
            return UpdateMapResponse(success=False, message=str(e))
        except Exception as e:  # noqa: BLE001 -- a service must answer, never die
            self.rospy.logerr("%s: update_map failed: %s", NAME, e)
            self.status("idle (failed: %s)" % e)
            return UpdateMapResponse(success=False, message="update_map failed: %s" % e)
        finally:
            self.lock.release()

    def _update(self, req):
        import actionlib
        from actionlib_msgs.msg import GoalStatus
        from lifelong_nav.msg import TrainGoal
        from lifelong_nav.srv import UpdateMapResponse
        from lifelong_nav import transfer_metrics as tm
        source_map = self.served_map
        if not source_map:
            raise UpdateRefused("the planner's served map is not known yet (%s/served_map)" % self.planner)
        check_writable(self.history_dir, "~history_dir")
        check_writable(self.map_dir, "~map_dir")
        path, name, created = map_for_request(req.map_name, req.yaml_text, self.maps_dir, self.map_dir,
                                              self.max_yaml_bytes)
        change = (req.change or "").strip()[:200]
        try:
            return self._transfer(path, name, source_map, change)
        except BaseException:
            # The change did not happen: a map file this request added goes (the served map's never: it is
            # another file, map_update.stored_map_name); the marker goes with it.
            if created and path != self.served_map and os.path.lexists(path):
                os.unlink(path)
            clear_pending(self.history_dir)
            raise

    def _change_rule(self):
        """(~change_options, ~change_options_min_states) as the parameter server holds them now."""
        return ([str(o) for o in self.rospy.get_param("~change_options", [])],
                int(self.rospy.get_param("~change_options_min_states", 100)))

    def _transfer(self, path, name, source_map, change=""):
        import actionlib
        from actionlib_msgs.msg import GoalStatus
        from lifelong_nav.msg import TrainGoal
        from lifelong_nav.srv import UpdateMapResponse
        from lifelong_nav import transfer_metrics as tm
        beta0 = tm.beta0(source_map, path)
        change_options, min_states = self._change_rule()
        options = self.options + options_for_change(change, path, change_options, min_states)
        self.status("%s%s: beta0 %.3f against %s; transferring (%s, %s%s)" % (
            name, " (%s)" % change if change else "", beta0, source_map, self.variant, self.profile,
            "".join(", " + o for o in options)))
        if not self.train.wait_for_server(self.rospy.Duration(30.0)):
            raise UpdateRefused("no planner answers on %s/train" % self.planner)
        goal = TrainGoal(map=path if path.startswith(self.map_dir) else name, profile=self.profile,
                         episodes=self.episodes, variant=self.variant, seed=self.seed, options=options)

        def feedback(f):
            self.status("%s: episode %d/%d, beta %.3f, training success %.2f, test success %s"
                        % (name, f.episode, f.episodes, f.beta, f.success_rate,
                           "%.3f" % f.test_success_rate if f.test_success_rate >= 0 else "-"))

        write_pending(self.history_dir, {
            "map": name, "map_file": path, "source_map_file": source_map, "change": change or "new map",
            "variant": self.variant, "profile": self.profile, "options": options, "seed": self.seed,
            "time": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")})
        self.train.send_goal(goal, feedback_cb=feedback)
        # Wall time: on a simulator in lockstep, ROS time runs many times faster than the training it waits for.
        deadline = time.monotonic() + self.train_timeout
        ended = None  # the terminal status can arrive before the result: up to 10 s more for it
        while self.train.get_result() is None and (ended is None or time.monotonic() < ended + 10.0):
            time.sleep(0.05)
            if ended is None and self.train.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE):
                ended = time.monotonic()
            if time.monotonic() > deadline or self.rospy.is_shutdown():
                self.train.cancel_goal()
                raise UpdateRefused("the transfer onto %s did not end within %.0f s (wall); cancelled, nothing "
                                    "swapped" % (name, self.train_timeout))
        result = self.train.get_result()
        state = self.train.get_state()
        if state != GoalStatus.SUCCEEDED or result is None or not result.success:
            raise UpdateRefused("the planner's transfer onto %s failed: %s"
                                % (name, result.message if result else actionlib.get_name_of_constant(
                                    GoalStatus, state)))
        try:
            folder = self.record(name, path, source_map, beta0, result, change, options)
        except Exception as e:  # noqa: BLE001 -- the planner has answered: say what it serves, whatever the record
            # Only a disk that filled or changed since check_writable gets here; the pending marker stays, so the
            # next start records the change.
            self.status("idle (last: %s, %s; record failed: %s)" % (
                name, "swapped" if result.swapped else "not swapped", e))
            return UpdateMapResponse(success=False, beta0=result.beta0, test_success_rate=result.test_success_rate,
                                     swapped=result.swapped,
                                     message="%s; the planner %s, but its record could not be written: %s" % (
                                         result.message, "serves the new map now" if result.swapped
                                         else "still serves %s" % source_map, e))
        clear_pending(self.history_dir)
        self.status("idle (last: %s, %s)" % (name, "swapped" if result.swapped else "not swapped"))
        return UpdateMapResponse(success=True, beta0=result.beta0, test_success_rate=result.test_success_rate,
                                 swapped=result.swapped,
                                 message="%s; record in %s" % (result.message, folder))

    def record(self, name, map_path, source_map, beta0, result, change="", options=None):
        summary = {
            "map": name, "map_file": map_path, "source_map_file": source_map, "change": change or "new map",
            "beta0_names": beta0, "beta0": result.beta0, "variant": self.variant, "profile": self.profile,
            "options": self.options if options is None else options, "seed": self.seed,
            "test_success_rate": result.test_success_rate, "optimal_path_rate": result.optimal_path_rate,
            "served_success_rate": result.served_success_rate, "swapped": result.swapped,
            "model": result.model_path, "message": result.message,
            "time": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        }
        title = "%s%s: %s transfer, beta0 %.3f, test success %.3f (%s)" % (
            name, " (%s)" % change if change else "", self.variant, result.beta0, result.test_success_rate,
            "swapped in" if result.swapped else "not swapped")
        # The folder is named by the map and, for a change such as "blocked V1-V2", by the change too.
        folder_name = name + ("_" + re.sub(r"[^A-Za-z0-9_]+", "_", change).strip("_") if change else "")
        return write_record(self.history_dir, folder_name, result.episodes_csv, result.evaluations_csv, title, summary)


def exit_after_failed_start():
    """The respawn backoff of the C++ nodes (respawn_backoff.h, docs/ros_api.md): with ~respawn_backoff, wait 1, 2,
    4 ... 60 s before exiting, so that roslaunch's respawn does not loop every second."""
    import time
    import rospy
    from lifelong_nav import _core
    if rospy.get_param("~respawn_backoff", False) is not True:
        return 1
    state = _core.backoff_state_file(rospy.get_name())
    delay = _core.record_start_failure(state, time.time())
    rospy.logfatal("%s: could not start; waiting %.0f s before exiting (respawn backoff, %s)", NAME, delay, state)
    end = time.monotonic() + delay
    while not rospy.is_shutdown() and time.monotonic() < end:
        time.sleep(0.1)
    return 1


def main():
    import rospy
    rospy.init_node(NAME)
    try:
        TransferManager()
    except KeyError as e:
        rospy.logfatal("%s: parameter %s is required (set by stack.launch)", NAME, e)
        return exit_after_failed_start()
    except (ValueError, OSError) as e:
        rospy.logfatal("%s: %s", NAME, e)
        return exit_after_failed_start()
    from lifelong_nav import _core
    _core.clear_start_failures(_core.backoff_state_file(rospy.get_name()))
    rospy.spin()
    return 0
