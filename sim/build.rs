//! Compiles the Bullet shim (`shim/chairlift_bullet.cpp`) with the `cc` crate.
//!
//! Debian's libbullet-dev ships two builds side by side: `bullet` (single
//! precision: `libBulletDynamics.so`, `btRigidBody::setDamping(float, float)`) and
//! `bullet-float64` (double precision: `libBulletDynamics-float64.so`,
//! `setDamping(double, double)`, Cflags `-DBT_USE_DOUBLE_PRECISION`). We want
//! double precision, so we take compile and link flags from pkg-config
//! `bullet-float64`. Compiling with `BT_USE_DOUBLE_PRECISION` against the
//! single-precision library (or the reverse) would silently be undefined
//! behaviour; the shim `static_assert`s `sizeof(btScalar) == 8` and calls
//! `setDamping(double, double)`, which only links against the float64 build.

fn main() {
    println!("cargo:rerun-if-changed=shim/chairlift_bullet.cpp");
    println!("cargo:rerun-if-changed=shim/chairlift_bullet.h");
    println!("cargo:rerun-if-changed=build.rs");

    let bullet = match pkg_config::Config::new()
        .atleast_version("3.0")
        .probe("bullet-float64")
    {
        Ok(lib) => lib,
        Err(e) => {
            println!(
                "cargo:warning=pkg-config bullet-float64 not found ({e}); install libbullet-dev (Debian ships the double-precision build as bullet-float64)"
            );
            std::process::exit(1);
        }
    };

    let mut build = cc::Build::new();
    build.cpp(true).file("shim/chairlift_bullet.cpp").include("shim");
    build.flag_if_supported("-std=c++14").flag_if_supported("-Wno-unused-parameter");
    for path in &bullet.include_paths {
        build.include(path);
    }
    let mut has_double = false;
    for (name, value) in &bullet.defines {
        if name == "BT_USE_DOUBLE_PRECISION" {
            has_double = true;
        }
        build.define(name, value.as_deref());
    }
    if !has_double {
        println!("cargo:warning=pkg-config bullet-float64 does not define BT_USE_DOUBLE_PRECISION; the shim's static_assert will reject the build");
    }
    build.compile("chairlift_bullet");
}
