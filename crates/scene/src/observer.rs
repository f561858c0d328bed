//! Observers: curve recorders and writers called every k steps, never per contact.

/// Error an observer may return (a writer's I/O error, …).
pub type ObserverError = Box<dyn std::error::Error + Send + Sync>;

/// Something called on the scene `S` every [`Observer::every`] steps.
pub trait Observer<S: ?Sized> {
    /// Call period in steps (≥ 1; 0 is treated as 1).
    fn every(&self) -> u64;
    /// Looks at the scene after a step whose count is a multiple of `every`.
    fn observe(&mut self, scene: &S) -> Result<(), ObserverError>;
    /// Looks at the scene once more when a driver that stops on a rule of its own (a
    /// protocol's loading loop) ends, whatever the step count; a writer closes its series
    /// here. [`crate::Scene::run`] never calls it. Default: nothing.
    fn finish(&mut self, scene: &S) -> Result<(), ObserverError> {
        let _ = scene;
        Ok(())
    }
}

/// A closure observer: `Every::new(100, |s: &MyScene| { … })`.
pub struct Every<F> {
    k: u64,
    f: F,
}

impl<F> Every<F> {
    /// Calls `f` every `k` steps.
    #[must_use]
    pub fn new(k: u64, f: F) -> Self {
        Self { k, f }
    }
}

impl<S: ?Sized, F: FnMut(&S)> Observer<S> for Every<F> {
    fn every(&self) -> u64 {
        self.k
    }
    fn observe(&mut self, scene: &S) -> Result<(), ObserverError> {
        (self.f)(scene);
        Ok(())
    }
}
