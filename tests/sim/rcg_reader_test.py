#!/usr/bin/python3
"""A game log of `mural sim serve --log`, read by a strict rcg version 5 reader.

The reader is written from the format's description (rcssserver 19's logger for
game_log_version 5, and what rcssmonitor's and librcsc's ParserV4 accept; docs/sim.md), not
from our writer: every line kind, all 22 player slots in every show, parameter names exactly
the server's. The test starts `mural sim serve --synch --port 0 --seed 3 --log FILE` (stopped by
its PID with SIGTERM), connects two players of one team and one of another over UDP
(NUL-terminated datagrams), a trainer that kicks off and rolls the ball, plays some cycles
in synch mode, and reads the log back.

usage: rcg_reader_test.py MURAL
"""

import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import time

# rcssserver 19.0.0's server parameters (ServerParam::addParams): the only names a log's
# server_param line may hold, written in this (byte) order.
SERVER_PARAMS = """
audio_cut_dist auto_mode back_dash_rate back_passes ball_accel_max ball_decay ball_rand ball_size
ball_speed_max ball_stuck_area ball_weight catch_ban_cycle catch_probability catchable_area_l
catchable_area_w ckick_margin clang_advice_win clang_define_win clang_del_win clang_info_win
clang_mess_delay clang_mess_per_cycle clang_meta_win clang_rule_win clang_win_size coach coach_msg_file
coach_port coach_w_referee connect_wait control_radius dash_angle_step dash_power_rate dist_noise_rate
drop_ball_time effort_dec effort_dec_thr effort_inc effort_inc_thr effort_init effort_min
extra_half_time extra_stamina fixed_teamname_l fixed_teamname_r focus_dist_noise_rate
forbid_kick_off_offside foul_cycles foul_detect_probability foul_exponent free_kick_faults
freeform_send_period freeform_wait_period fullstate_l fullstate_r game_log_compression game_log_dated
game_log_dir game_log_fixed game_log_fixed_name game_log_version game_logging game_over_wait goal_width
goalie_max_moves golden_goal half_time hear_decay hear_inc hear_max illegal_defense_dist_x
illegal_defense_duration illegal_defense_number illegal_defense_width inertia_moment keepaway
keepaway_length keepaway_log_dated keepaway_log_dir keepaway_log_fixed keepaway_log_fixed_name
keepaway_logging keepaway_start keepaway_width kick_off_wait kick_power_rate kick_rand
kick_rand_factor_l kick_rand_factor_r kickable_margin land_dist_noise_rate land_focus_dist_noise_rate
landmark_file log_date_format log_times max_back_tackle_power max_catch_angle max_dash_angle
max_dash_power max_goal_kicks max_monitors max_tackle_power maxmoment maxneckang maxneckmoment maxpower
min_catch_angle min_dash_angle min_dash_power minmoment minneckang minneckmoment minpower nr_extra_halfs
nr_normal_halfs offside_active_area_size offside_kick_margin olcoach_port old_coach_hear
pen_allow_mult_kicks pen_before_setup_wait pen_coach_moves_players pen_dist_x pen_max_extra_kicks
pen_max_goalie_dist_x pen_nr_kicks pen_random_winner pen_ready_wait pen_setup_wait pen_taken_wait
penalty_shoot_outs player_accel_max player_decay player_rand player_size player_speed_max
player_speed_max_min player_weight point_to_ban point_to_duration port prand_factor_l prand_factor_r
profile proper_goal_kicks quantize_step quantize_step_l record_messages recover_dec recover_dec_thr
recover_init recover_min recv_step red_card_probability say_coach_cnt_max say_coach_msg_size
say_msg_size send_comms send_step send_vi_step sense_body_step side_dash_rate simulator_step
slow_down_factor slowness_on_top_for_left_team slowness_on_top_for_right_team stamina_capacity
stamina_inc_max stamina_max start_goal_l start_goal_r stopped_ball_vel synch_micro_sleep synch_mode
synch_offset synch_see_offset tackle_back_dist tackle_cycles tackle_dist tackle_exponent
tackle_power_rate tackle_rand_factor tackle_width team_actuator_noise team_l_start team_r_start
text_log_compression text_log_dated text_log_dir text_log_fixed text_log_fixed_name text_logging
use_offside verbose visible_angle visible_distance wind_ang wind_dir wind_force wind_none wind_rand
wind_random
""".split()

# PlayerParam's 29 names, alphabetical.
PLAYER_PARAMS = """
allow_mult_default_type catchable_area_l_stretch_max catchable_area_l_stretch_min
dash_power_rate_delta_max dash_power_rate_delta_min effort_max_delta_factor effort_min_delta_factor
extra_stamina_delta_max extra_stamina_delta_min foul_detect_probability_delta_factor
inertia_moment_delta_factor kick_power_rate_delta_max kick_power_rate_delta_min
kick_rand_delta_factor kickable_margin_delta_max kickable_margin_delta_min
new_dash_power_rate_delta_max new_dash_power_rate_delta_min new_stamina_inc_max_delta_factor
player_decay_delta_max player_decay_delta_min player_size_delta_factor player_speed_max_delta_max
player_speed_max_delta_min player_types pt_max random_seed stamina_inc_max_delta_factor subs_max
""".split()

# A player type's 30 fields, in the server's order (id first).
PLAYER_TYPE_FIELDS = """
id player_speed_max stamina_inc_max player_decay inertia_moment dash_power_rate player_size
kickable_margin kick_rand extra_stamina effort_max effort_min kick_power_rate
foul_detect_probability catchable_area_l_stretch unum_far_length unum_too_far_length
team_far_length team_too_far_length player_max_observation_length ball_vel_far_length
ball_vel_too_far_length ball_max_observation_length flag_chg_far_length flag_chg_too_far_length
flag_max_observation_length dist_noise_rate focus_dist_noise_rate land_dist_noise_rate
land_focus_dist_noise_rate
""".split()

PLAY_MODES = set("""
play_on time_over kick_off_l kick_off_r kick_in_l kick_in_r free_kick_l free_kick_r corner_kick_l
corner_kick_r goal_kick_l goal_kick_r goal_l goal_r drop_ball offside_l offside_r penalty_kick_l
penalty_kick_r first_half_over pause human_judge foul_charge_l foul_charge_r foul_push_l
foul_push_r foul_multiple_attack_l foul_multiple_attack_r foul_ballout_l foul_ballout_r
back_pass_l back_pass_r free_kick_fault_l free_kick_fault_r catch_fault_l catch_fault_r
indirect_free_kick_l indirect_free_kick_r penalty_setup_l penalty_setup_r penalty_ready_l
penalty_ready_r penalty_taken_l penalty_taken_r penalty_miss_l penalty_miss_r penalty_score_l
penalty_score_r illegal_defense_l illegal_defense_r
""".split())

NUM = r"-?(?:\d+(?:\.\d*)?|\.\d+)(?:e[-+]?\d+)?"
BALL = re.compile(rf"^\(show (\d+) \(\(b\) ({NUM}) ({NUM}) ({NUM}) ({NUM})\)")
# ((SIDE UNUM) TYPE STATE X Y VX VY BODY NECK [AX AY] (v Q W) (s ST EF RC CAP) [(f S U)] (c x11))
PLAYER = re.compile(
    rf" \(\(([lr]) (\d+)\) (\d+) (0|0x[0-9a-f]+) ({NUM}) ({NUM}) ({NUM}) ({NUM}) ({NUM}) ({NUM})"
    rf"(?: ({NUM}) ({NUM}))? \(v ([hl]) ({NUM})\) \(s ({NUM}) ({NUM}) ({NUM}) ({NUM})\)"
    rf"(?: \(f [lr] \d+\))? \(c((?: \d+){{11}})\)\)")


class Bad(Exception):
    pass


def params(line, head):
    """[(name, value)] of `(head (name value)...)`; values numbers or quoted strings."""
    if not line.startswith(f"({head} ") or not line.endswith(")"):
        raise Bad(f"not a {head} line: {line[:60]!r}")
    body = line[len(head) + 2:-1]
    out = []
    for m in re.finditer(r"\(([a-z_0-9]+) (\"[^\"]*\"|[^()\s]+)\)|(\S)", body):
        if m.group(3):
            raise Bad(f"{head}: stray {m.group(3)!r} in {body[max(0, m.start() - 20):m.end() + 20]!r}")
        value = m.group(2)
        if not value.startswith('"') and not re.fullmatch(NUM, value):
            raise Bad(f"{head}: {m.group(1)} has the value {value!r}")
        out.append((m.group(1), value))
    return out


def read_rcg(text):
    """Checks `text` as an rcg v5 file; returns what it read."""
    if not text.endswith("\n"):
        raise Bad("the file does not end with a newline")
    lines = text[:-1].split("\n")
    if lines[0] != "ULG5":
        raise Bad(f"header {lines[0]!r}, not ULG5")
    for i, line in enumerate(lines[1:], 2):
        if not line.startswith("("):  # ParserV4 stops at the first such line
            raise Bad(f"line {i} does not start with '(': {line[:40]!r}")
    sp = params(lines[1], "server_param")
    names = [n for n, _ in sp]
    unknown = [n for n in names if n not in SERVER_PARAMS]
    if unknown:
        raise Bad(f"server_param names the server does not have: {unknown}")
    if names != sorted(names) or len(set(names)) != len(names):
        raise Bad("server_param is not in the server's order, once each")
    pp = dict(params(lines[2], "player_param"))
    if [n for n, _ in params(lines[2], "player_param")] != PLAYER_PARAMS:
        raise Bad(f"player_param names: {list(pp)}")
    types = int(pp["player_types"])
    for t in range(types):
        fields = params(lines[3 + t], "player_type")
        if [n for n, _ in fields] != PLAYER_TYPE_FIELDS or fields[0][1] != str(t):
            raise Bad(f"player_type line {t}: {[n for n, _ in fields]}")
    got = {"server_param": dict(sp), "player_param": pp, "shows": [], "playmodes": [],
           "teams": [], "msgs": []}
    for i, line in enumerate(lines[3 + types:], 4 + types):
        head = line[1:].split(" ", 1)[0]
        if head == "show":
            m = BALL.match(line)
            if not m:
                raise Bad(f"line {i}: no show time and ball: {line[:80]!r}")
            rest = line[m.end():]
            players = []
            while rest.startswith(" (("):
                p = PLAYER.match(rest)
                if not p:
                    raise Bad(f"line {i}: a player that is not ULG5's: {rest[:160]!r}")
                players.append(p)
                rest = rest[p.end():]
            if rest != ")":
                raise Bad(f"line {i}: after the players: {rest[:60]!r}")
            if len(players) != 22:  # 1..21 players: "Illegal player info"
                raise Bad(f"line {i}: {len(players)} players, not 22")
            slots = [(p.group(1), int(p.group(2))) for p in players]
            if slots != [(s, u) for s in "lr" for u in range(1, 12)]:
                raise Bad(f"line {i}: slots in the order {slots}")
            got["shows"].append((int(m.group(1)), players))
        elif head == "playmode":
            m = re.fullmatch(r"\(playmode (\d+) ([a-z_]+)\)", line)
            if not m or m.group(2) not in PLAY_MODES:
                raise Bad(f"line {i}: {line!r}")
            got["playmodes"].append((int(m.group(1)), m.group(2)))
        elif head == "team":
            m = re.fullmatch(r"\(team (\d+) (\S{1,31}) (\S{1,31}) (\d+) (\d+)(?: \d+ \d+ \d+ \d+)?\)",
                             line)
            if not m:
                raise Bad(f"line {i}: {line!r}")
            got["teams"].append(m.groups())
        elif head == "msg":
            m = re.fullmatch(r'\(msg (\d+) (\d+) "(.{3,})"\)', line)
            if not m:
                raise Bad(f"line {i}: {line!r}")
            got["msgs"].append((int(m.group(1)), int(m.group(2)), m.group(3)))
        else:
            raise Bad(f"line {i}: a line kind ULG5 has not: {line[:40]!r}")
    return got


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    mural = os.path.abspath(sys.argv[1])
    with tempfile.TemporaryDirectory(prefix="rcg_reader_test.") as tmp:
        log = os.path.join(tmp, "game.rcg")
        server = subprocess.Popen([mural, "sim", "serve", "--synch", "--port", "0", "--seed", "3",
                                   "--log", log], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                  text=True)
        try:
            first = server.stdout.readline()
            m = re.search(r"players [0-9.]+:(\d+) ", first)
            if not m:
                raise Bad(f"no port on the server's first line: {first!r}")
            port = int(m.group(1))
            play(port)
        finally:
            if server.poll() is None:
                os.kill(server.pid, signal.SIGTERM)
            try:
                server.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.kill(server.pid, signal.SIGKILL)
                server.wait()
        with open(log, encoding="ascii") as f:
            got = read_rcg(f.read())
    check(got)
    print("rcg_reader_test: ok")
    return 0


class Client:
    def __init__(self, port):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(5)
        self.to = ("127.0.0.1", port)

    def send(self, text):
        self.sock.sendto(text.encode() + b"\0", self.to)

    def receive(self):
        data, self.to = self.sock.recvfrom(16384)
        return data.rstrip(b"\0").decode()

    def until(self, prefix):
        for _ in range(100):
            m = self.receive()
            if m.startswith(prefix):
                return m
        raise Bad(f"no message starting with {prefix!r}")


CYCLES = 30


def play(port):
    """Two players of Left and one of Right; kick-off (play_on); the ball rolling."""
    players = []
    for team in ("Left", "Left", "Right"):
        c = Client(port)
        c.send(f"(init {team} (version 15))")
        c.until("(init ")
        players.append(c)
    trainer = Client(port + 1)
    trainer.send("(init (version 15))")
    trainer.until("(init ok)")
    # Then server_param, player_param and one player_type line per type.
    types = re.search(r"\(player_types (\d+)\)", trainer.until("(player_param"))
    for _ in range(int(types.group(1))):
        trainer.until("(player_type")
    for c in players:
        c.until("(think)")
        c.send("(done)")
    for command, reply in (("(move (player Left 1) -10 0 0 0 0)", "(ok move)"),
                           ("(change_mode play_on)", "(ok change_mode)"),
                           ("(move (ball) 50 0 0 2 0)", "(ok move)")):
        trainer.send(command)
        if trainer.until("(") != reply:
            raise Bad(f"{command}: not {reply}")
    for _ in range(CYCLES):
        for c in players:
            c.until("(think)")
            c.send("(dash 40)(done)")
    for c in players:
        c.send("(bye)")


def check(got):
    if got["server_param"].get("synch_mode") != "1":
        raise Bad(f"synch_mode {got['server_param'].get('synch_mode')} under --synch")
    if got["player_param"]["random_seed"] != "3":
        raise Bad(f"random_seed {got['player_param']['random_seed']}, not the server's 3")
    times = [t for t, _ in got["shows"]]
    if not times or times[0] < 1 or times != sorted(times):
        raise Bad(f"show times {times[:5]}...: none before kick-off, never going back")
    if got["playmodes"][0][0] != times[0]:
        raise Bad("the first playmode line is not at the first show")
    if "before_kick_off" in (m for _, m in got["playmodes"]):
        raise Bad("before_kick_off logged")
    connected = {("l", 1), ("l", 2), ("r", 1)}
    for t, players in got["shows"]:
        for p in players:
            slot = (p.group(1), int(p.group(2)))
            state = int(p.group(4), 16)
            if (slot in connected) != (state & 0x1 == 1):
                raise Bad(f"show {t}: {slot} state {p.group(4)}")
            if slot not in connected and p.group(5, 6) != (str(-3 * slot[1] if slot[0] == "l"
                                                                 else 3 * slot[1]), "-37"):
                raise Bad(f"show {t}: absent {slot} at {p.group(5, 6)}")
    if [(a, b) for _, a, b, _, _ in got["teams"]][:1] != [("Left", "Right")]:
        raise Bad(f"team lines {got['teams']}")
    last_time, board, text = got["msgs"][-1]
    m = re.fullmatch(r"\(result \d{12} Left_(\d+)-vs-Right_(\d+)\)", text)
    if board != 1 or not m or last_time != times[-1]:
        raise Bad(f"the last line is not the result: {got['msgs'][-1]}")
    # With a trainer the referee is off (as rcssserver's with coach mode on): no goal
    # although the ball crossed the goal line.
    if m.groups() != ("0", "0"):
        raise Bad(f"result {m.groups()}, not 0-0")


if __name__ == "__main__":
    try:
        sys.exit(main())
    except (Bad, OSError, socket.timeout) as e:
        print(f"rcg_reader_test: FAILED: {e}", file=sys.stderr)
        sys.exit(1)
