//! What the run loop shows user code of a run, through a trait the simulator owns (as rapier's
//! `PhysicsPipeline::step` takes its `PhysicsHooks` and `EventHandler`): the simulator knows
//! nothing of what observes it. An on-line estimator, a logger or a test implements
//! [`StepObserver`]; `()` is the observer that does nothing.

use super::cdr::Cdr;
use super::msgs::{self, Message};
use super::record::Recorder;
use super::scenario::ResolvedScenario;
use super::sensors::Readings;
use super::testbed::Testbed;

/// Sees each step's sensor readings, as a rover's on-board software would, and may record
/// messages of its own into the run's recording.
pub trait StepObserver {
    /// Whether it reads the F/T sensor and the potentiometer even when nothing is recorded
    /// (their noise streams are then drawn; without it a run that records nothing reads only
    /// the encoder and the motion capture).
    fn needs_readings(&self) -> bool {
        false
    }

    /// Called after every step with that step's readings (`readings.t` is the time after the
    /// step); may record messages through `out`.
    fn observe(&mut self, readings: &Readings, out: &mut Outbox<'_>) -> anyhow::Result<()> {
        let _ = (readings, out);
        Ok(())
    }
}

impl StepObserver for () {}

/// Where an observer's messages go: the run's recorder, through the run loop's reused CDR
/// buffer.
pub struct Outbox<'a> {
    recorder: &'a mut dyn Recorder,
    buf: &'a mut Cdr,
}

impl<'a> Outbox<'a> {
    /// An outbox onto `recorder`, encoding in `buf`.
    pub fn new(recorder: &'a mut dyn Recorder, buf: &'a mut Cdr) -> Outbox<'a> {
        Outbox { recorder, buf }
    }

    /// Whether messages are kept (build none when not).
    pub fn enabled(&self) -> bool {
        self.recorder.enabled()
    }

    /// Records `msg` at simulated time `t` [s] on its topic.
    pub fn send<'m, M: Message<'m>>(&mut self, t: f64, msg: &M) -> anyhow::Result<()> {
        self.recorder.record(M::TOPIC, t, msgs::encode(msg, self.buf))
    }
}

/// Makes the observers of runs from their scenarios: how the layer above the simulator (the
/// command line) hands a campaign its runs' observers without the campaign knowing what they
/// are. Shared by the campaign's worker threads.
pub trait Observers: Sync {
    /// Checks what of `resolved` the observers read, before any run (an error names the
    /// field), and describes what they will do with it, as resolved (what a campaign's digest
    /// covers besides the scenario: equal descriptions, equal observers).
    fn check(&self, resolved: &ResolvedScenario) -> anyhow::Result<String>;
    /// The observer of one run of `resolved` on `tb`.
    fn make(&self, resolved: &ResolvedScenario, tb: &Testbed) -> anyhow::Result<Box<dyn StepObserver>>;
}

/// No observers: every scenario passes, every run is observed by `()`.
pub struct NoObservers;

impl Observers for NoObservers {
    fn check(&self, _: &ResolvedScenario) -> anyhow::Result<String> {
        Ok(String::new())
    }
    fn make(&self, _: &ResolvedScenario, _: &Testbed) -> anyhow::Result<Box<dyn StepObserver>> {
        Ok(Box::new(()))
    }
}
