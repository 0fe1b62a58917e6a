//! Cross-check tier. The same scene of falling clumps on 1 and 2 threads gives bit-identical
//! sphere positions (forces summed in the fixed order of the sorted neighbour lists).

use repose::verify::thread_independence;

#[test]
fn one_and_two_threads_identical() {
    let c = thread_independence().unwrap();
    assert!(c.pass, "{c:?}");
}
