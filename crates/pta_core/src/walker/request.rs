//! What the walker was asked to do: stand, or walk with a step command (for a number of steps
//! or until told otherwise).

use crate::gait::planner::StepCommand;

/// The walking request.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Request {
    /// Stand; a walk under way finishes its planned steps and stops. `cmd` is the last command
    /// given (reported by `Walker::command`, not walked).
    Stand { cmd: StepCommand },
    /// Walk with `cmd`.
    Walk {
        cmd: StepCommand,
        /// Steps still to plan: None walks until told otherwise; Some(0) means the last step is
        /// planned and the walk stops after it (planned steps that an event drops are given
        /// back, so it can grow again).
        steps_left: Option<u32>,
    },
}

impl Default for Request {
    fn default() -> Request {
        Request::Stand {
            cmd: StepCommand::default(),
        }
    }
}

impl Request {
    /// Walk with `cmd` until told otherwise; a zero command means stand.
    pub fn walk(cmd: StepCommand) -> Request {
        if cmd.is_zero() {
            Request::Stand { cmd }
        } else {
            Request::Walk {
                cmd,
                steps_left: None,
            }
        }
    }

    /// Walk `steps` steps with `cmd`; zero steps means stand.
    pub fn steps(cmd: StepCommand, steps: u32) -> Request {
        if steps > 0 {
            Request::Walk {
                cmd,
                steps_left: Some(steps),
            }
        } else {
            Request::Stand { cmd }
        }
    }

    /// The step command (the last one given, when standing).
    pub fn cmd(&self) -> StepCommand {
        match *self {
            Request::Stand { cmd } | Request::Walk { cmd, .. } => cmd,
        }
    }

    pub fn is_walk(&self) -> bool {
        matches!(self, Request::Walk { .. })
    }

    /// The command for one more step; None when the walk is over, and the request is Stand from
    /// then on.
    pub fn next_step(&mut self) -> Option<StepCommand> {
        match *self {
            Request::Walk { cmd, steps_left } if steps_left != Some(0) => Some(cmd),
            _ => {
                self.stop();
                None
            }
        }
    }

    /// A step was planned: one fewer to go.
    pub fn step_planned(&mut self) {
        if let Request::Walk {
            steps_left: Some(n),
            ..
        } = self
        {
            *n = n.saturating_sub(1);
        }
    }

    /// `n` planned steps were dropped: they are to be planned again (when standing there is
    /// nothing to give back to).
    pub fn give_back(&mut self, n: u32) {
        if let Request::Walk {
            steps_left: Some(left),
            ..
        } = self
        {
            *left += n;
        }
    }

    /// Stand from now on, keeping the command for reporting.
    pub fn stop(&mut self) {
        *self = Request::Stand { cmd: self.cmd() };
    }
}
