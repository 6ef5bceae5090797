//! A joint with no restoring torque is reported, naming the joint, and not solved into a
//! silent guess: a passive file with no moment at the DIP, and a load (the FDS alone, which
//! inserts on P2) that leaves nothing of the network crossing the DIP. Every angle of that
//! DIP is then as much a rest as any other.

use extensor_model::ModelError;
use extensor_model::free_posture::{FreeFinger, FreeFingerLoads, FreePostureOptions};
use extensor_model::passive::{Curve, PassiveModel};
use extensor_model::skeleton::{Joint, Posture};

use super::common::*;

#[test]
fn a_dip_that_nothing_holds_is_an_error_naming_it() {
    let mut passive: PassiveModel = kamper();
    passive.joints[2].curve = Curve::None;
    let model = model("full");
    let loads = FreeFingerLoads {
        muscles: [("FDS".to_string(), 2.9)].into_iter().collect(),
        ..Default::default()
    };
    let opts = FreePostureOptions::default();
    let mut finger = FreeFinger::new(&model, &loads, &passive, opts).unwrap();
    // Nothing the FDS reaches puts a force on P3.
    let start = Posture::new(20.0, 20.0, 10.0);
    let at = finger.evaluate(start, None).unwrap();
    assert_eq!(at.network_nmm[2], 0.0);
    assert_eq!(at.passive_nmm[2], 0.0);
    match finger.solve(start) {
        Err(ModelError::FreePosture(f)) => {
            assert_eq!(f.joint, Some(Joint::DipFlexion));
            let text = ModelError::FreePosture(f).to_string();
            assert!(
                text.contains("dip_flexion") && text.contains("no restoring torque"),
                "{text}"
            );
        }
        other => panic!(
            "expected an error naming the DIP, got {:?}",
            other.map(|r| r.evaluation.posture)
        ),
    }
}
