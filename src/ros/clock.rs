//! Time for the node: the system clock, or a simulated clock fed from `/clock`, and the fixed-
//! rate tick schedule on either, with lateness and overrun accounting.
//!
//! Tick times lie on one grid (`k * period`): in simulation the grid is aligned to multiples
//! of the period in sim time, on the wall clock it starts at the first tick. When the clock has
//! moved past several grid points (the loop was late, or `/clock` jumped), one tick is run for
//! the latest due point and the skipped ones are counted as missed, as rcl timers do. A clock
//! that goes backwards (simulator reset) restarts the grid and is counted.

use super::input_wake::InputWake;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use crate::msgs::Time;

#[derive(Debug, Default)]
struct SimState {
    now: Option<Time>,
    /// Wall instant of the last update.
    updated_at: Option<Instant>,
    updates: u64,
    backwards: u64,
    interrupted: bool,
}

/// The simulated clock: the latest `/clock` value, shared between the thread that receives
/// `/clock` and the control loop that waits on it.
#[derive(Debug, Clone, Default)]
pub struct SimClock {
    inner: Arc<(Mutex<SimState>, Condvar)>,
}

impl SimClock {
    pub fn new() -> Self {
        Self::default()
    }

    fn lock(&self) -> MutexGuard<'_, SimState> {
        // A poisoned lock only means a thread panicked while holding it; the data is plain.
        self.inner.0.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// A new `/clock` sample.
    pub fn update(&self, t: Time) {
        let mut s = self.lock();
        if let Some(prev) = s.now {
            if t < prev {
                s.backwards += 1;
            }
        }
        s.now = Some(t);
        s.updated_at = Some(Instant::now());
        s.updates += 1;
        drop(s);
        self.inner.1.notify_all();
    }

    /// The simulated time, or `None` before the first `/clock` message.
    pub fn now(&self) -> Option<Time> {
        self.lock().now
    }

    pub fn updates(&self) -> u64 {
        self.lock().updates
    }

    pub fn backwards_jumps(&self) -> u64 {
        self.lock().backwards
    }

    /// Wall time since the last `/clock` message.
    pub fn age(&self) -> Option<Duration> {
        self.lock().updated_at.map(|t| t.elapsed())
    }

    /// Wakes every waiter (used at shutdown).
    pub fn interrupt(&self) {
        self.lock().interrupted = true;
        self.inner.1.notify_all();
    }

    /// Waits until the clock shows at least `target`, at most `timeout` of wall time. Returns
    /// the clock value and the wall instant of the update that made it, or `None` on timeout
    /// or interrupt.
    pub fn wait_until(&self, target: Time, timeout: Duration) -> Option<(Time, Instant)> {
        let deadline = Instant::now() + timeout;
        let mut s = self.lock();
        loop {
            if s.interrupted {
                return None;
            }
            if let (Some(now), Some(at)) = (s.now, s.updated_at) {
                if now >= target {
                    return Some((now, at));
                }
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return None;
            }
            s = match self.inner.1.wait_timeout(s, left) {
                Ok((g, _)) => g,
                Err(e) => e.into_inner().0,
            };
        }
    }

    /// Waits for any update after `updates_seen`, at most `timeout`.
    pub fn wait_update(&self, updates_seen: u64, timeout: Duration) -> bool {
        let deadline = Instant::now() + timeout;
        let mut s = self.lock();
        while s.updates == updates_seen && !s.interrupted {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return false;
            }
            s = match self.inner.1.wait_timeout(s, left) {
                Ok((g, _)) => g,
                Err(e) => e.into_inner().0,
            };
        }
        s.updates != updates_seen
    }
}

/// The grid arithmetic, without any clock: given the current time, which tick is due?
#[derive(Debug, Clone)]
pub struct TickGrid {
    period_ns: i64,
    next_ns: Option<i64>,
    last_ns: Option<i64>,
    pending_reset: bool,
}

/// A tick that is due.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Due {
    /// The grid time of the tick.
    pub stamp_ns: i64,
    /// Grid points skipped before it.
    pub missed: u64,
    /// The clock went backwards and the grid was restarted.
    pub reset: bool,
}

impl TickGrid {
    pub fn new(period: Duration) -> Self {
        TickGrid {
            period_ns: i64::try_from(period.as_nanos()).unwrap_or(i64::MAX).max(1),
            next_ns: None,
            last_ns: None,
            pending_reset: false,
        }
    }

    pub fn period_ns(&self) -> i64 {
        self.period_ns
    }

    /// Starts the grid at `t0` (the first tick is due at `t0`).
    pub fn start_at(&mut self, t0_ns: i64) {
        self.next_ns = Some(t0_ns);
        self.last_ns = None;
    }

    /// Starts the grid at the first multiple of the period at or after `now`.
    pub fn start_aligned(&mut self, now_ns: i64) {
        let p = self.period_ns;
        self.start_at(now_ns.div_euclid(p) * p + if now_ns.rem_euclid(p) == 0 { 0 } else { p });
    }

    /// The grid time of the next tick, if started.
    pub fn next_ns(&self) -> Option<i64> {
        self.next_ns
    }

    /// Changes the period; the grid restarts at the next multiple of the new period after the
    /// last tick (or is left unstarted).
    pub fn set_period(&mut self, period: Duration) {
        self.period_ns = i64::try_from(period.as_nanos()).unwrap_or(i64::MAX).max(1);
        if let Some(last) = self.last_ns {
            self.start_aligned(last + 1);
            self.last_ns = Some(last);
        }
    }

    /// Given the clock's `now`, the tick that is due, if any. Starts an unstarted grid
    /// aligned at `now`.
    pub fn poll(&mut self, now_ns: i64) -> Option<Due> {
        if let Some(last) = self.last_ns {
            if now_ns < last {
                self.start_aligned(now_ns);
                self.pending_reset = true;
            }
        }
        let next = match self.next_ns {
            Some(n) => n,
            None => {
                self.start_aligned(now_ns);
                self.next_ns.unwrap_or(now_ns)
            }
        };
        if now_ns < next {
            return None;
        }
        let behind = (now_ns - next) / self.period_ns;
        let stamp = next + behind * self.period_ns;
        self.last_ns = Some(stamp);
        self.next_ns = Some(stamp + self.period_ns);
        Some(Due {
            stamp_ns: stamp,
            missed: u64::try_from(behind).unwrap_or(0),
            reset: std::mem::take(&mut self.pending_reset),
        })
    }
}

/// Timing statistics of the tick loop, over the node's life and over the current window.
#[derive(Debug, Clone, Default)]
pub struct TickStats {
    pub ticks: u64,
    pub missed: u64,
    /// Ticks whose work took longer than one period.
    pub overruns: u64,
    pub clock_resets: u64,
    pub max_lateness: Duration,
    pub max_work: Duration,
    window_start: Option<Instant>,
    window_first_tick: Option<Instant>,
    window_last_tick: Option<Instant>,
    window_ticks: u64,
    window_missed: u64,
    window_overruns: u64,
    window_late_sum: Duration,
    window_late_max: Duration,
    window_work_max: Duration,
    /// Lateness and work time of every tick of the window, for their percentiles (reused
    /// from window to window: no allocation once they have grown to a window's ticks).
    window_late: Vec<Duration>,
    window_work: Vec<Duration>,
}

/// A summary of one statistics window.
#[derive(Debug, Clone, Default)]
pub struct WindowStats {
    pub seconds: f64,
    pub ticks: u64,
    pub rate_hz: f64,
    pub missed: u64,
    pub overruns: u64,
    pub mean_lateness: Duration,
    /// Median of the window's tick lateness (nearest rank).
    pub p50_lateness: Duration,
    /// 99th percentile of the window's tick lateness (nearest rank).
    pub p99_lateness: Duration,
    pub max_lateness: Duration,
    pub max_work: Duration,
    /// 99th percentile of the window's tick work time (nearest rank).
    pub p99_work: Duration,
}

/// The `q` quantile (0..=1) of `v` by nearest rank; reorders `v`. Zero when empty.
pub fn quantile(v: &mut [Duration], q: f64) -> Duration {
    if v.is_empty() {
        return Duration::ZERO;
    }
    let rank = ((q.clamp(0.0, 1.0) * v.len() as f64).ceil() as usize).clamp(1, v.len());
    *v.select_nth_unstable(rank - 1).1
}

impl TickStats {
    pub fn record(&mut self, lateness: Duration, missed: u64, reset: bool) {
        self.ticks += 1;
        self.missed += missed;
        if reset {
            self.clock_resets += 1;
        }
        self.max_lateness = self.max_lateness.max(lateness);
        let now = Instant::now();
        self.window_start.get_or_insert(now);
        self.window_first_tick.get_or_insert(now);
        self.window_last_tick = Some(now);
        self.window_ticks += 1;
        self.window_missed += missed;
        self.window_late_sum += lateness;
        self.window_late_max = self.window_late_max.max(lateness);
        self.window_late.push(lateness);
    }

    pub fn record_work(&mut self, work: Duration, period: Duration) {
        self.max_work = self.max_work.max(work);
        self.window_work_max = self.window_work_max.max(work);
        self.window_work.push(work);
        if work > period {
            self.overruns += 1;
            self.window_overruns += 1;
        }
    }

    /// Summarises and restarts the window.
    pub fn take_window(&mut self) -> WindowStats {
        let now = Instant::now();
        let seconds = self
            .window_start
            .map(|s| now.duration_since(s).as_secs_f64())
            .unwrap_or(0.0);
        let w = WindowStats {
            seconds,
            ticks: self.window_ticks,
            // Ticks per second between the window's first and last tick.
            rate_hz: match (self.window_first_tick, self.window_last_tick) {
                (Some(a), Some(b)) if b > a => {
                    self.window_ticks.saturating_sub(1) as f64 / b.duration_since(a).as_secs_f64()
                }
                _ => 0.0,
            },
            missed: self.window_missed,
            overruns: self.window_overruns,
            mean_lateness: if self.window_ticks > 0 {
                self.window_late_sum / u32::try_from(self.window_ticks).unwrap_or(u32::MAX)
            } else {
                Duration::ZERO
            },
            max_lateness: self.window_late_max,
            p50_lateness: quantile(&mut self.window_late, 0.5),
            p99_lateness: quantile(&mut self.window_late, 0.99),
            max_work: self.window_work_max,
            p99_work: quantile(&mut self.window_work, 0.99),
        };
        self.window_late.clear();
        self.window_work.clear();
        // The next window starts now, so idle time counts in `seconds`.
        self.window_start = Some(now);
        self.window_first_tick = None;
        self.window_last_tick = None;
        self.window_ticks = 0;
        self.window_missed = 0;
        self.window_overruns = 0;
        self.window_late_sum = Duration::ZERO;
        self.window_late_max = Duration::ZERO;
        self.window_work_max = Duration::ZERO;
        w
    }
}

/// Where time comes from.
#[derive(Debug, Clone)]
pub enum TimeSource {
    /// The system clock; ticks are scheduled on the monotonic clock.
    Wall,
    /// `/clock`.
    Sim(SimClock),
}

/// One tick to run.
#[derive(Debug, Clone, Copy)]
pub struct Tick {
    pub index: u64,
    /// The tick's time on the node's time base (sim time, or system time on the grid).
    pub stamp: Time,
    /// How late the loop woke, in wall time (from the deadline, or in simulation from the
    /// `/clock` update that made the tick due).
    pub lateness: Duration,
    /// Grid points skipped before this tick.
    pub missed: u64,
    /// The wall instant the tick started.
    pub started: Instant,
}

/// The fixed-rate loop's timer over a [`TimeSource`].
#[derive(Debug)]
pub struct Ticker {
    source: TimeSource,
    grid: TickGrid,
    /// Wall mode: system time and monotonic instant of grid time 0.
    wall_origin: Option<(i64, Instant)>,
    index: u64,
    pub stats: TickStats,
}

/// What [`Ticker::wait`] saw.
#[derive(Debug, Clone, Copy)]
pub enum Wait {
    Tick(Tick),
    /// Nothing due within the wait budget (no `/clock`, or simulation paused).
    Idle,
    /// A watched input arrived before the next tick was due (wall time only): its stamp on
    /// the node's time base and the wall instant it woke.
    Input(Time, Instant),
}

impl Ticker {
    pub fn new(source: TimeSource, period: Duration) -> Self {
        Ticker {
            source,
            grid: TickGrid::new(period),
            wall_origin: None,
            index: 0,
            stats: TickStats::default(),
        }
    }

    pub fn period(&self) -> Duration {
        Duration::from_nanos(u64::try_from(self.grid.period_ns()).unwrap_or(0))
    }

    pub fn source(&self) -> &TimeSource {
        &self.source
    }

    pub fn set_period(&mut self, period: Duration) {
        self.grid.set_period(period);
        if matches!(self.source, TimeSource::Wall) {
            self.wall_origin = None;
            self.grid = TickGrid::new(period);
        }
    }

    /// Switches between wall and simulated time; the grid restarts.
    pub fn set_source(&mut self, source: TimeSource) {
        let period = self.period();
        self.source = source;
        self.grid = TickGrid::new(period);
        self.wall_origin = None;
    }

    /// The node's current time on this source (`None` in simulation before `/clock`).
    pub fn now(&self) -> Option<Time> {
        match &self.source {
            TimeSource::Wall => Some(Time::now_system()),
            TimeSource::Sim(c) => c.now(),
        }
    }

    /// Waits for the next tick, at most `budget` of wall time.
    pub fn wait(&mut self, budget: Duration) -> Wait {
        self.wait_or_input(budget, None)
    }

    /// [`Ticker::wait`]; on wall time, with `wake`, a watched input that arrives first ends
    /// the wait early ([`Wait::Input`]).
    pub fn wait_or_input(&mut self, budget: Duration, wake: Option<&mut InputWake>) -> Wait {
        match self.source.clone() {
            TimeSource::Wall => self.wait_wall(budget, wake),
            TimeSource::Sim(c) => self.wait_sim(&c, budget),
        }
    }

    /// The node time of the wall instant `at` on the grid's time base (wall time only).
    fn wall_stamp(&self, at: Instant) -> Option<Time> {
        let (t0_sys, t0_inst) = self.wall_origin?;
        let ns = if at >= t0_inst {
            i64::try_from(at.duration_since(t0_inst).as_nanos()).unwrap_or(i64::MAX)
        } else {
            -i64::try_from(t0_inst.duration_since(at).as_nanos()).unwrap_or(i64::MAX)
        };
        Some(Time::from_nanos(t0_sys.saturating_add(ns)))
    }

    fn wait_wall(&mut self, budget: Duration, wake: Option<&mut InputWake>) -> Wait {
        let period_ns = self.grid.period_ns();
        let (t0_sys, t0_inst) = *self.wall_origin.get_or_insert_with(|| {
            // Grid time 0 is the next multiple of the period in system time, so stamps are
            // round numbers like in simulation.
            let inst = Instant::now();
            let sys = Time::now_system().to_nanos();
            let aligned = (sys.div_euclid(period_ns) + 1) * period_ns;
            let ahead = Duration::from_nanos(u64::try_from(aligned - sys).unwrap_or(0));
            (aligned, inst + ahead)
        });
        if self.grid.next_ns().is_none() {
            self.grid.start_at(0);
        }
        let next = self.grid.next_ns().unwrap_or(0);
        let deadline = t0_inst + Duration::from_nanos(u64::try_from(next).unwrap_or(0));
        let now = Instant::now();
        if now < deadline {
            let sleep = deadline - now;
            let (d, idle) = if sleep > budget {
                (budget, true)
            } else {
                (sleep, false)
            };
            let input = match wake {
                Some(w) => w.sleep(d),
                None => {
                    std::thread::sleep(d);
                    false
                }
            };
            if input {
                let woke = Instant::now();
                if woke < deadline {
                    if let Some(stamp) = self.wall_stamp(woke) {
                        return Wait::Input(stamp, woke);
                    }
                }
            } else if idle {
                return Wait::Idle;
            }
        }
        let woke = Instant::now();
        let elapsed = i64::try_from(woke.duration_since(t0_inst).as_nanos()).unwrap_or(i64::MAX);
        let Some(due) = self.grid.poll(elapsed) else {
            return Wait::Idle;
        };
        let sched = t0_inst + Duration::from_nanos(u64::try_from(due.stamp_ns).unwrap_or(0));
        let lateness = woke.saturating_duration_since(sched);
        self.finish(due, Time::from_nanos(t0_sys + due.stamp_ns), lateness, woke)
    }

    fn wait_sim(&mut self, clock: &SimClock, budget: Duration) -> Wait {
        let target = match self.grid.next_ns() {
            Some(n) => Time::from_nanos(n),
            None => match clock.now() {
                Some(now) => {
                    self.grid.start_aligned(now.to_nanos());
                    Time::from_nanos(self.grid.next_ns().unwrap_or(now.to_nanos()))
                }
                None => {
                    if clock.wait_update(0, budget) {
                        return self.wait_sim(clock, Duration::ZERO);
                    }
                    return Wait::Idle;
                }
            },
        };
        // A clock that went backwards is below any target: look at it directly.
        let now = clock.now();
        let got = match now {
            Some(n) if self.grid_would_reset(n) => clock.wait_until(n, Duration::ZERO),
            _ => clock.wait_until(target, budget),
        };
        let Some((now, updated_at)) = got else {
            return Wait::Idle;
        };
        let Some(due) = self.grid.poll(now.to_nanos()) else {
            return Wait::Idle;
        };
        let woke = Instant::now();
        let lateness = woke.saturating_duration_since(updated_at);
        self.finish(due, Time::from_nanos(due.stamp_ns), lateness, woke)
    }

    fn grid_would_reset(&self, now: Time) -> bool {
        self.grid.last_ns.is_some_and(|last| now.to_nanos() < last)
    }

    fn finish(&mut self, due: Due, stamp: Time, lateness: Duration, woke: Instant) -> Wait {
        self.stats.record(lateness, due.missed, due.reset);
        let tick = Tick {
            index: self.index,
            stamp,
            lateness,
            missed: due.missed,
            started: woke,
        };
        self.index += 1;
        Wait::Tick(tick)
    }
}

/// The node's time: system time, or `/clock` while `use_sim_time` is true.
#[derive(Debug, Clone)]
pub struct NodeClock {
    use_sim: Arc<AtomicBool>,
    sim: SimClock,
}

impl NodeClock {
    pub fn new(use_sim: bool) -> Self {
        NodeClock {
            use_sim: Arc::new(AtomicBool::new(use_sim)),
            sim: SimClock::new(),
        }
    }

    pub fn use_sim_time(&self) -> bool {
        self.use_sim.load(Ordering::SeqCst)
    }

    pub fn set_use_sim_time(&self, on: bool) {
        self.use_sim.store(on, Ordering::SeqCst);
    }

    pub fn sim(&self) -> &SimClock {
        &self.sim
    }

    /// ROS time now (zero in simulation before the first `/clock`, as rclcpp).
    pub fn now(&self) -> Time {
        if self.use_sim_time() {
            self.sim.now().unwrap_or(Time::ZERO)
        } else {
            Time::now_system()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: i64 = 1_000_000;

    #[test]
    fn quantile_by_nearest_rank() {
        let ms = |v: u64| Duration::from_millis(v);
        assert_eq!(quantile(&mut [], 0.99), Duration::ZERO);
        assert_eq!(quantile(&mut [ms(3)], 0.99), ms(3));
        let mut v: Vec<Duration> = (1..=200).rev().map(ms).collect();
        assert_eq!(quantile(&mut v, 0.99), ms(198));
        assert_eq!(quantile(&mut v, 0.5), ms(100));
        assert_eq!(quantile(&mut v, 1.0), ms(200));
    }

    #[test]
    fn window_reports_lateness_p99() {
        let mut st = TickStats::default();
        for i in 0..1000u64 {
            // 990 ticks 0.1 ms late, 10 ticks 3 ms late: p99 is still 0.1 ms, the max 3 ms
            let late = if i % 100 == 7 { 3000 } else { 100 };
            st.record(Duration::from_micros(late), 0, false);
        }
        let w = st.take_window();
        assert_eq!(w.p99_lateness, Duration::from_micros(100));
        assert_eq!(w.max_lateness, Duration::from_micros(3000));
        st.record(Duration::from_micros(5000), 0, false);
        st.record(Duration::from_micros(10), 0, false);
        let w = st.take_window();
        assert_eq!(w.p99_lateness, Duration::from_micros(5000));
        assert_eq!(st.take_window().p99_lateness, Duration::ZERO);
    }

    #[test]
    fn grid_runs_each_point_once() {
        let mut g = TickGrid::new(Duration::from_millis(5));
        g.start_at(0);
        assert_eq!(
            g.poll(0),
            Some(Due {
                stamp_ns: 0,
                missed: 0,
                reset: false
            })
        );
        assert_eq!(g.poll(MS), None);
        assert_eq!(g.poll(5 * MS).map(|d| d.stamp_ns), Some(5 * MS));
        assert_eq!(g.poll(6 * MS), None);
    }

    #[test]
    fn grid_skips_missed_points() {
        let mut g = TickGrid::new(Duration::from_millis(5));
        g.start_at(0);
        g.poll(0);
        let d = g.poll(17 * MS).unwrap();
        assert_eq!(d.stamp_ns, 15 * MS);
        assert_eq!(d.missed, 2);
        assert_eq!(g.next_ns(), Some(20 * MS));
    }

    #[test]
    fn grid_aligns_and_resets_on_backwards_clock() {
        let mut g = TickGrid::new(Duration::from_millis(5));
        let d = g.poll(12 * MS);
        assert_eq!(d, None); // aligned to 15 ms
        assert_eq!(g.next_ns(), Some(15 * MS));
        assert_eq!(g.poll(15 * MS).map(|d| d.stamp_ns), Some(15 * MS));
        // Simulator reset to 1 ms: restart at 5 ms.
        let d = g.poll(MS);
        assert_eq!(d, None);
        assert_eq!(g.next_ns(), Some(5 * MS));
        let d = g.poll(5 * MS).unwrap();
        assert!(d.reset); // reported with the first tick after it
    }

    #[test]
    fn grid_reset_is_reported_when_due() {
        let mut g = TickGrid::new(Duration::from_millis(5));
        g.start_at(100 * MS);
        g.poll(100 * MS);
        let d = g.poll(0).unwrap();
        assert!(d.reset);
        assert_eq!(d.stamp_ns, 0);
    }

    #[test]
    fn sim_ticker_follows_clock() {
        let clock = SimClock::new();
        let mut t = Ticker::new(TimeSource::Sim(clock.clone()), Duration::from_millis(5));
        assert!(matches!(t.wait(Duration::from_millis(1)), Wait::Idle));
        clock.update(Time::from_nanos(10 * MS));
        let Wait::Tick(k) = t.wait(Duration::from_millis(100)) else {
            panic!("no tick")
        };
        assert_eq!(k.stamp, Time::from_nanos(10 * MS));
        assert!(matches!(t.wait(Duration::from_millis(1)), Wait::Idle));
        clock.update(Time::from_nanos(31 * MS));
        let Wait::Tick(k) = t.wait(Duration::from_millis(100)) else {
            panic!("no tick")
        };
        assert_eq!(k.stamp, Time::from_nanos(30 * MS));
        assert_eq!(k.missed, 3);
        // Backwards.
        clock.update(Time::from_nanos(0));
        let Wait::Tick(k) = t.wait(Duration::from_millis(100)) else {
            panic!("no tick")
        };
        assert_eq!(k.stamp, Time::from_nanos(0));
        assert_eq!(t.stats.clock_resets, 1);
        assert_eq!(clock.backwards_jumps(), 1);
    }

    #[test]
    fn sim_wait_is_woken_by_another_thread() {
        let clock = SimClock::new();
        let c2 = clock.clone();
        let h = std::thread::spawn(move || {
            for i in 1..=20 {
                std::thread::sleep(Duration::from_millis(1));
                c2.update(Time::from_nanos(i * MS));
            }
        });
        let mut t = Ticker::new(TimeSource::Sim(clock.clone()), Duration::from_millis(5));
        let mut stamps = vec![];
        for _ in 0..200 {
            if let Wait::Tick(k) = t.wait(Duration::from_millis(50)) {
                stamps.push(k.stamp.to_nanos() / MS);
            }
            if stamps.last() == Some(&20) {
                break;
            }
        }
        let _ = h.join();
        assert_eq!(stamps.last(), Some(&20));
        assert!(stamps.windows(2).all(|w| w[1] > w[0]), "{stamps:?}");
        clock.interrupt();
        assert!(clock
            .wait_until(Time::from_nanos(1_000 * MS), Duration::from_secs(5))
            .is_none());
    }

    #[test]
    fn wall_ticker_ticks_at_rate() {
        let mut t = Ticker::new(TimeSource::Wall, Duration::from_millis(2));
        let start = Instant::now();
        let mut n = 0;
        let mut last = None;
        while n < 20 {
            if let Wait::Tick(k) = t.wait(Duration::from_millis(50)) {
                assert_eq!(k.stamp.to_nanos() % (2 * MS), 0, "stamps on the 2 ms grid");
                if let Some(prev) = last {
                    assert!(k.stamp > prev);
                }
                last = Some(k.stamp);
                n += 1;
            }
            assert!(start.elapsed() < Duration::from_secs(5));
        }
        assert!(start.elapsed() >= Duration::from_millis(38));
        let w = t.stats.take_window();
        assert_eq!(w.ticks, 20);
    }
}
