//! Many environments stepped at once on rayon's threads.

use std::sync::Arc;

use rayon::prelude::*;

use super::env::{Choice, Env, Step};
use super::EnvSpec;

/// Environments below this many per thread's share are not worth a task of their own.
const MIN_PER_TASK: usize = 4;

/// `n` environments of one spec, their observations in one row-major block (`n` rows of
/// [`super::Layout::len`]). An environment whose episode ended is reset on its next step
/// (Gymnasium's `NEXT_STEP` autoreset): that step ignores its action and reports the new
/// episode's first observation with no reward.
#[derive(Debug)]
pub struct VecEnv {
    envs: Vec<Env>,
    width: usize,
    /// The pool that steps them; `None`: rayon's global pool.
    pool: Option<rayon::ThreadPool>,
}

impl VecEnv {
    /// `n` environments of `spec` on `threads` threads (`None`: every core).
    pub fn new(spec: EnvSpec, n: usize, threads: Option<usize>) -> anyhow::Result<VecEnv> {
        if n == 0 {
            return Err(harness::error::input("num_envs: must be at least 1"));
        }
        let pool = match threads {
            None => None,
            Some(0) => return Err(harness::error::input("threads: must be at least 1")),
            Some(t) => Some(rayon::ThreadPoolBuilder::new().num_threads(t).build()?),
        };
        let spec = Arc::new(spec);
        let envs: Vec<Env> = (0..n).map(|_| Env::new(spec.clone())).collect();
        let width = envs[0].layout().len();
        Ok(VecEnv { envs, width, pool })
    }

    #[must_use]
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// One observation row's length.
    #[must_use]
    pub fn width(&self) -> usize {
        self.width
    }

    #[must_use]
    pub fn envs(&self) -> &[Env] {
        &self.envs
    }

    /// Resets every environment: environment `i` with seed `seed + i` (Gymnasium's rule for
    /// one seed), or its own generator going on. `obs` holds `len() · width()` values.
    pub fn reset(&mut self, seed: Option<u64>, obs: &mut [f32], out: &mut [Step]) -> anyhow::Result<()> {
        self.check(obs, out);
        let width = self.width;
        let work = |envs: &mut [Env], obs: &mut [f32], out: &mut [Step]| {
            envs.par_iter_mut()
                .zip(obs.par_chunks_mut(width))
                .zip(out.par_iter_mut())
                .enumerate()
                .with_min_len(MIN_PER_TASK)
                .map(|(i, ((env, row), step))| {
                    *step = env.reset(seed.map(|s| s.wrapping_add(i as u64)), Choice::default(), row)?;
                    Ok(())
                })
                .collect::<anyhow::Result<()>>()
        };
        match &self.pool {
            Some(p) => p.install(|| work(&mut self.envs, obs, out)),
            None => work(&mut self.envs, obs, out),
        }
    }

    /// Steps every environment with its row of `actions` (`len()` pairs), resetting each
    /// that had ended. Allocates nothing, but for a reset's new episode.
    pub fn step(&mut self, actions: &[[f64; 2]], obs: &mut [f32], out: &mut [Step]) -> anyhow::Result<()> {
        self.check(obs, out);
        assert_eq!(actions.len(), self.envs.len(), "one action per environment");
        let width = self.width;
        let work = |envs: &mut [Env], obs: &mut [f32], out: &mut [Step]| {
            envs.par_iter_mut()
                .zip(obs.par_chunks_mut(width))
                .zip(out.par_iter_mut())
                .zip(actions.par_iter())
                .with_min_len(MIN_PER_TASK)
                .map(|(((env, row), step), action)| {
                    *step = if env.done() { env.reset(None, Choice::default(), row)? } else { env.step(*action, row) };
                    Ok(())
                })
                .collect::<anyhow::Result<()>>()
        };
        match &self.pool {
            Some(p) => p.install(|| work(&mut self.envs, obs, out)),
            None => work(&mut self.envs, obs, out),
        }
    }

    fn check(&self, obs: &[f32], out: &[Step]) {
        assert_eq!(obs.len(), self.envs.len() * self.width, "one observation row per environment");
        assert_eq!(out.len(), self.envs.len(), "one step report per environment");
    }
}
