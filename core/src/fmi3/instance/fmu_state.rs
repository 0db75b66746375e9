//! fmi3GetFMUState, fmi3SetFMUState and their serialization: the frame of the FMI 2.0
//! layer ([`serialize`]: magic, format version, GUID, length, checksum) around a payload
//! marked as FMI 3.0's, holding the instance state and the model's own encoding.

use fmi_sys::fmi3 as sys;

use super::{Instance, Snapshot, OK, PAYLOAD_MARK};
use crate::fmi::logger::number;
use crate::fmi::serialize::{self, Put, Reader};
use crate::fmi::state_machine::Interface;
use crate::fmi3::state_machine::State;
use crate::fmi3::Fmi3Model;

impl<M: Fmi3Model> Instance<M> {
    /// fmi3GetFMUState.
    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot { state: self.state, model: self.model.clone() }
    }

    /// fmi3SetFMUState: a state of an instance of the same interface.
    pub fn restore(&mut self, snapshot: &Snapshot<M>) -> Result<sys::fmi3Status, String> {
        if let Some(other) = snapshot.interface().filter(|&i| i != self.interface) {
            return Err(format!(
                "the FMU state was taken from a {} instance, and this one is for {}",
                other.name(),
                self.interface.name()
            ));
        }
        self.state = snapshot.state;
        self.model = snapshot.model.clone();
        self.event(|| {
            format!("fmi3SetFMUState: restored a state {} at time {} s", self.state, number(self.model.time()))
        });
        Ok(OK)
    }
}

impl<M: Fmi3Model> Snapshot<M> {
    /// The interface of the instance it was taken from, as far as its state tells.
    fn interface(&self) -> Option<Interface> {
        match self.state {
            State::EventMode | State::ContinuousTimeMode => Some(Interface::ModelExchange),
            State::StepMode | State::StepDiscarded => Some(Interface::CoSimulation),
            _ => self.model.interface(),
        }
    }

    /// fmi3SerializeFMUState: the framed bytes.
    pub fn serialize(&self) -> Vec<u8> {
        let mut payload = Vec::new();
        payload.put_u32(PAYLOAD_MARK);
        payload.put_u32(u32::from(self.state.bit()));
        let mut model = Vec::new();
        self.model.encode(&mut model);
        payload.put_bytes(&model);
        serialize::frame(M::GUID, &payload)
    }

    /// fmi3DeserializeFMUState: bytes that [`serialize`](Self::serialize) wrote, checked
    /// field by field and for consistency of the instance state with the model's phase.
    pub fn deserialize(bytes: &[u8]) -> Result<Self, String> {
        let payload = serialize::unframe(bytes, M::GUID)?;
        let mut r = Reader::new(payload);
        if r.u32()? != PAYLOAD_MARK {
            return Err("serialized state is not an FMI 3.0 state of this FMU (an FMI 2.0 one?)".into());
        }
        let bit = r.u32()?;
        let state = u16::try_from(bit)
            .ok()
            .and_then(State::from_bit)
            .ok_or_else(|| format!("serialized state has no valid instance state ({bit})"))?;
        let model = M::decode(r.bytes()?)?;
        r.finish()?;
        let consistent = matches!(
            (state, model.interface()),
            (State::Instantiated | State::InitializationMode, None)
                | (State::StepMode | State::StepDiscarded, Some(Interface::CoSimulation))
                | (State::EventMode | State::ContinuousTimeMode, Some(Interface::ModelExchange))
                | (State::Terminated, Some(_))
                | (State::Error, _)
        );
        if !consistent {
            let phase =
                model.interface().map_or("not initialized".to_string(), |i| format!("initialized for {}", i.name()));
            return Err(format!("serialized state is inconsistent: instance state {state} with a model {phase}"));
        }
        Ok(Snapshot { state, model })
    }
}
