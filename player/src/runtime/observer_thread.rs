//! An [`Observer`] on a thread of its own (issue 33): the loop copies what the observer would
//! read — the period's [`Cycle`] and the plant's [`Readings`] — and hands it over; the
//! statistics and the log (the GZMP analysis, the log's encoding) then cost the loop only the
//! copy. The observer sees the periods in order and reads the same numbers, so its statistics
//! and its log are the same, byte for byte, as in line.
//!
//! Periods travel in batches of [`BATCH_CYCLES`] (one hand-over a period would wake the
//! thread 200 times a simulated second; see the log's writer thread). A few batches circulate
//! and come back to be refilled: no allocation a period once they are in use.

use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::{Scope, ScopedJoinHandle};

use wbc_compiler::trajectory::Sample;

use super::fall::Fall;
use super::readings::Readings;
use super::{Cycle, Observer, RunError};
use crate::control::CycleReport;
use crate::plant::Sensors;

/// Periods per hand-over (160 ms of a 5 ms plan).
const BATCH_CYCLES: usize = 32;

/// Batches in circulation: the loop fills one while the thread reads another.
const BATCHES: usize = 3;

/// One period as the observer would have seen it.
struct Record {
    now: Sample,
    next: Sample,
    report: CycleReport,
    encoders: Vec<f64>,
    targets: Vec<f64>,
    controller_us: f64,
    fall: Option<Fall>,
    readings: Readings,
}

impl Record {
    fn new(c: &Cycle) -> Self {
        Self {
            now: *c.now,
            next: *c.next,
            report: *c.report,
            encoders: vec![0.0; c.encoders.len()],
            targets: vec![0.0; c.targets.len()],
            controller_us: 0.0,
            fall: None,
            readings: Readings::new(c.encoders.len()),
        }
    }

    fn copy(&mut self, plant: &dyn Sensors, c: &Cycle, fall: Option<&Fall>) {
        self.now = *c.now;
        self.next = *c.next;
        self.report = *c.report;
        self.encoders.clear();
        self.encoders.extend_from_slice(c.encoders);
        self.targets.clear();
        self.targets.extend_from_slice(c.targets);
        self.controller_us = c.controller_us;
        match (fall, &mut self.fall) {
            (None, f) => *f = None,
            (Some(a), Some(b)) => b.clone_from(a),
            (Some(a), f) => *f = Some(a.clone()),
        }
        self.readings.fill(plant);
    }

    fn cycle(&self) -> Cycle<'_> {
        Cycle {
            now: &self.now,
            next: &self.next,
            report: &self.report,
            encoders: &self.encoders,
            targets: &self.targets,
            controller_us: self.controller_us,
        }
    }
}

/// Records of a batch; the first `len` are filled.
#[derive(Default)]
struct Batch {
    records: Vec<Record>,
    len: usize,
}

/// The loop's side: an [`Observer`] that hands each period over to the thread.
struct Front<'scope> {
    tx: Option<SyncSender<Batch>>,
    spare: Receiver<Batch>,
    filling: Batch,
    handle: Option<ScopedJoinHandle<'scope, Result<(), RunError>>>,
}

fn stopped() -> RunError {
    RunError::Log("the observer's thread stopped".into())
}

impl Front<'_> {
    /// Sends the batch being filled; the next from the spares.
    fn hand_over(&mut self) -> Result<(), RunError> {
        let next = self.spare.recv().unwrap_or_default();
        let full = std::mem::replace(&mut self.filling, next);
        let sent = self.tx.as_ref().map(|tx| tx.send(full));
        if matches!(sent, Some(Ok(()))) {
            return Ok(());
        }
        // The thread has stopped: its error.
        Err(self.join().err().unwrap_or_else(stopped))
    }

    /// The thread's outcome, once it has read what was handed over.
    fn join(&mut self) -> Result<(), RunError> {
        self.tx = None;
        match self.handle.take() {
            Some(h) => h.join().unwrap_or_else(|_| Err(stopped())),
            None => Ok(()),
        }
    }

    /// Hands over what is left and waits for the thread.
    fn finish(&mut self) -> Result<(), RunError> {
        if self.filling.len > 0 && self.tx.is_some() {
            self.hand_over()?;
        }
        self.join()
    }
}

impl Observer for Front<'_> {
    fn cycle(
        &mut self,
        plant: &dyn Sensors,
        cycle: &Cycle,
        fall: Option<&Fall>,
    ) -> Result<(), RunError> {
        let b = &mut self.filling;
        if b.len == b.records.len() {
            b.records.push(Record::new(cycle));
        }
        b.records[b.len].copy(plant, cycle, fall);
        b.len += 1;
        if b.len == BATCH_CYCLES {
            self.hand_over()?;
        }
        Ok(())
    }
}

/// The thread's side: the periods in the order they came, then the batch back.
fn serve<O: Observer>(
    observer: &mut O,
    rx: Receiver<Batch>,
    back: SyncSender<Batch>,
) -> Result<(), RunError> {
    for mut batch in rx {
        for r in &batch.records[..batch.len] {
            observer.cycle(&r.readings, &r.cycle(), r.fall.as_ref())?;
        }
        batch.len = 0;
        // The loop may have finished and gone: nothing left to refill.
        let _ = back.send(batch);
    }
    Ok(())
}

/// Runs `f` with an observer that hands every period to `observer` on a thread of its own,
/// within `scope`; in line when no thread can be had.
pub fn observe_on_thread<'scope, 'env, O, R>(
    scope: &'scope Scope<'scope, 'env>,
    observer: &'scope mut O,
    f: impl FnOnce(&mut dyn Observer) -> Result<R, RunError>,
) -> Result<R, RunError>
where
    O: Observer + Send,
{
    let (tx, rx) = sync_channel::<Batch>(BATCHES);
    let (back, spare) = sync_channel::<Batch>(BATCHES);
    for _ in 1..BATCHES {
        let _ = back.send(Batch::default());
    }
    // The observer goes to the thread through a channel, so that it comes back when no
    // thread can be had.
    let (give, take) = std::sync::mpsc::channel::<&'scope mut O>();
    let spawned = std::thread::Builder::new()
        .name("wbc-observer".into())
        .spawn_scoped(scope, move || match take.recv() {
            Ok(o) => serve(o, rx, back),
            Err(_) => Ok(()),
        });
    let handle = match spawned {
        Ok(h) => h,
        Err(_) => return f(observer),
    };
    if let Err(e) = give.send(observer) {
        return f(e.0);
    }
    let mut front = Front {
        tx: Some(tx),
        spare,
        filling: Batch::default(),
        handle: Some(handle),
    };
    let r = f(&mut front);
    // The loop's error first (a thread's error it met is in it); else the thread's.
    let finished = front.finish();
    let r = r?;
    finished.map(|()| r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use wbc_compiler::trajectory::{ComRef, HandRef};

    /// Counts the periods it sees and their times; fails at the period `fail_at`.
    struct Count {
        times: Vec<f64>,
        fail_at: Option<usize>,
        thread: Option<std::thread::ThreadId>,
    }

    impl Observer for Count {
        fn cycle(&mut self, s: &dyn Sensors, c: &Cycle, _: Option<&Fall>) -> Result<(), RunError> {
            self.thread = Some(std::thread::current().id());
            assert_eq!(s.time(), 0.0);
            if self.fail_at == Some(self.times.len()) {
                return Err(RunError::Log(format!("failed at {}", c.next.t)));
            }
            self.times.push(c.next.t);
            Ok(())
        }
    }

    fn sample(t: f64) -> Sample {
        Sample {
            t,
            com: ComRef {
                pos: [0.0; 3],
                vel: [0.0; 3],
                acc: [0.0; 3],
            },
            zmp: Default::default(),
            force: Default::default(),
            hands: [HandRef {
                pos: [0.0; 3],
                quat: [1.0, 0.0, 0.0, 0.0],
                vel: [0.0; 3],
                acc: [0.0; 3],
                active: false,
                contact: false,
            }; 2],
            object: Default::default(),
            feet: None,
        }
    }

    /// Feeds `n` periods to `observer` through the thread; the first error.
    fn feed(observer: &mut Count, n: usize) -> Result<usize, RunError> {
        let plant = Readings::new(2);
        std::thread::scope(|s| {
            observe_on_thread(s, observer, |o| {
                let report = CycleReport::default();
                for k in 0..n {
                    let (now, next) = (sample(k as f64), sample(k as f64 + 1.0));
                    let c = Cycle {
                        now: &now,
                        next: &next,
                        report: &report,
                        encoders: &[0.0, 0.0],
                        targets: &[0.0, 0.0],
                        controller_us: 0.0,
                    };
                    o.cycle(&plant, &c, None)?;
                }
                Ok(n)
            })
        })
    }

    #[test]
    fn every_period_arrives_in_order_on_another_thread() {
        let mut o = Count {
            times: Vec::new(),
            fail_at: None,
            thread: None,
        };
        // Not a multiple of the batch: the last batch is handed over at the end.
        let n = 5 * BATCH_CYCLES + 3;
        assert_eq!(feed(&mut o, n).unwrap(), n);
        let want: Vec<f64> = (0..n).map(|k| k as f64 + 1.0).collect();
        assert_eq!(o.times, want);
        assert_ne!(o.thread, Some(std::thread::current().id()));
    }

    #[test]
    fn the_observers_error_stops_the_loop() {
        let mut o = Count {
            times: Vec::new(),
            fail_at: Some(20),
            thread: None,
        };
        let e = feed(&mut o, 1000).unwrap_err().to_string();
        assert_eq!(e, "log: failed at 21");
        assert_eq!(o.times.len(), 20);
    }
}
