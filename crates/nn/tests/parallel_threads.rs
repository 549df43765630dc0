//! A [`ParallelBank`] starts one worker thread per group besides the caller's and joins them
//! all when dropped (alone in this test binary, so that no other test starts threads
//! meanwhile).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use idlearn_nn::{Bank, BankConfig, Normalizer, ParallelBank};

/// Threads of this process (Linux: one entry per task under `/proc/self/task`).
fn threads() -> usize {
    std::fs::read_dir("/proc/self/task").unwrap().count()
}

#[test]
#[cfg(target_os = "linux")]
fn workers_start_with_the_bank_and_end_with_it() {
    let bank = Bank::new_random(&BankConfig::table_i(), Normalizer::identity(17, 5), 1).unwrap();
    let before = threads();
    let parallel = ParallelBank::new(bank, 1, 3).unwrap();
    assert_eq!(threads(), before + 2);
    drop(parallel);
    // the join returns when a worker has exited, a moment before the kernel drops its entry
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(2);
    while threads() != before && std::time::Instant::now() < deadline {
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    assert_eq!(threads(), before);
}
