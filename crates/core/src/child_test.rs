//! Tests that run part of themselves in a child process (behind the `test-support` feature):
//! a real SIGKILL, a real restart from what the killed process left on disk. The child is one
//! ignored test of the same test binary, run again by its exact name; its folder comes
//! through an environment variable, and without that variable the test is a no-op.
//!
//! ```text
//! const CHILD: ChildTest = ChildTest::new(module_path!(), "child_run", "MY_KILL_TEST_DIR");
//! #[test]
//! #[ignore = "helper: the kill test runs it in a child process"]
//! fn child_run() {
//!     let Some(dir) = CHILD.dir() else { return };
//!     // … the run, its result written to `dir`
//! }
//! // in the kill test: `CHILD.command(&dir).spawn()`, then kill it, then run it again
//! ```

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// One ignored test of this test binary that a test runs in a child process.
#[derive(Debug, Clone, Copy)]
pub struct ChildTest {
    /// The `module_path!()` of the test's module (the test binary's crate first).
    module: &'static str,
    /// The test function.
    test: &'static str,
    /// The environment variable that holds the child's folder.
    dir_var: &'static str,
}

impl ChildTest {
    /// The test function `test` of the module `module` (that module's `module_path!()`, so
    /// that the name stays right wherever the module sits in the test binary), its folder
    /// taken from the environment variable `dir_var`.
    #[must_use]
    pub const fn new(module: &'static str, test: &'static str, dir_var: &'static str) -> Self {
        Self {
            module,
            test,
            dir_var,
        }
    }

    /// The name libtest gives the child test, as its `--exact` filter wants it: the module
    /// path without the crate (the test binary itself), then the function.
    #[must_use]
    pub fn name(&self) -> String {
        match self.module.split_once("::") {
            Some((_, inner)) => format!("{inner}::{}", self.test),
            None => self.test.to_owned(),
        }
    }

    /// In the child: its folder; `None` where the test runs without it (as an ordinary
    /// ignored test, not as a child).
    #[must_use]
    pub fn dir(&self) -> Option<PathBuf> {
        std::env::var_os(self.dir_var).map(PathBuf::from)
    }

    /// In the parent: this test binary run again for the child test alone (exact name,
    /// ignored tests included, one test thread) with its folder `dir`; the child's stdout is
    /// dropped and its stderr goes to the parent's. Add arguments and variables, then spawn.
    ///
    /// # Panics
    /// Where the path of the running test binary is unknown to the operating system.
    #[must_use]
    pub fn command(&self, dir: &Path) -> Command {
        let mut c = Command::new(std::env::current_exe().expect("the test binary's own path"));
        c.arg(self.name())
            .args(["--exact", "--ignored", "--test-threads=1"])
            .env(self.dir_var, dir)
            .stdout(Stdio::null())
            .stderr(Stdio::inherit());
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_name_is_the_module_path_inside_the_binary() {
        assert_eq!(
            ChildTest::new("suite::checkpoint_kill", "child", "X").name(),
            "checkpoint_kill::child"
        );
        assert_eq!(
            ChildTest::new("suite::a::b", "child", "X").name(),
            "a::b::child"
        );
        // a test at the root of its binary
        assert_eq!(ChildTest::new("kill", "child", "X").name(), "child");
    }
}
