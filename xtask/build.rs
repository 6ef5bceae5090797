//! Links the xtask binary as a position-dependent executable: as a PIE it carried 185,000
//! relative relocations (4.4 MB) that the loader applied at every start, 4.5 ms and 880 page
//! faults of each command's time, more than a small scene's whole solve. The libraries are
//! unchanged (position independent, as cargo builds them); only the final link differs.
fn main() {
    println!("cargo:rustc-link-arg-bins=-no-pie");
}
