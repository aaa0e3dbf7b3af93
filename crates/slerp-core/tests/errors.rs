//! The core error type: messages and locations.

mod support;

use support::*;

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

#[test]
fn test_error_display() {
    let e = CoreError::NonFinite {
        arg: "q0",
        index: 3,
    };
    assert_eq!(e.to_string(), "q0[3] contains NaN or infinity");
    assert_eq!(e.index(), Some(3));
    let e = CoreError::Length {
        arg: "t",
        expected: "5 or 1".into(),
        got: 2,
    };
    assert_eq!(e.to_string(), "t has 2 items, expected 5 or 1");
    assert_eq!(e.index(), None);
    assert_eq!(e.arg(), "t");
}
