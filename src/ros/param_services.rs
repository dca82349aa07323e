//! The six `rcl_interfaces` parameter services (`~/get_parameters`, `~/get_parameter_types`,
//! `~/list_parameters`, `~/describe_parameters`, `~/set_parameters`,
//! `~/set_parameters_atomically`) and `/parameter_events`, served from a [`ParamTable`].
//!
//! ros2-client 0.12.1 has built-in parameter services (`NodeOptions::start_parameter_services`,
//! with `parameter_validator`), but its `describe_parameters` answers "(description missing,
//! not implemented)" with no ranges and no read-only flag, and its `/parameter_events` writer
//! keeps one sample. These services are built on ros2-client's `Server` instead.

use std::sync::{mpsc, Arc, Mutex};

use futures::StreamExt;
use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces::{
    DescribeParametersRequest, DescribeParametersResponse, GetParameterTypesRequest,
    GetParameterTypesResponse, GetParametersRequest, GetParametersResponse, ListParametersRequest,
    ListParametersResponse, SetParametersAtomicallyResponse, SetParametersRequest,
    SetParametersResponse,
};
use ros2_client::{
    Message, MessageTypeName, Name, Node, Publisher, Server, ServiceMapping, ServiceTypeName,
};

use super::clock::NodeClock;
use super::error::NodeError;
use super::logger::RosLogger;
use super::param_requests as requests;
use super::param_wire as wire;
use super::qos;
use crate::bridge::param_table::ParamTable;
use ros_args::{NodeIdentity, ParamValue, RosArgs};

type Changes = mpsc::Sender<Vec<(String, ParamValue)>>;

/// The servers and what they serve.
pub struct ParamServices {
    get: Server<GetParametersRequest, GetParametersResponse>,
    get_types: Server<GetParameterTypesRequest, GetParameterTypesResponse>,
    list: Server<ListParametersRequest, ListParametersResponse>,
    describe: Server<DescribeParametersRequest, DescribeParametersResponse>,
    set: Server<SetParametersRequest, SetParametersResponse>,
    set_atomic: Server<SetParametersRequest, SetParametersAtomicallyResponse>,
    events: Publisher<raw::ParameterEvent>,
    table: Arc<Mutex<ParamTable>>,
    changes: Changes,
    logger: RosLogger,
    clock: NodeClock,
    fqn: String,
}

fn server<Req, Resp>(
    node: &mut Node,
    args: &RosArgs,
    id: &NodeIdentity,
    name: &str,
    ty: &str,
) -> Result<Server<Req, Resp>, NodeError>
where
    Req: Message + Clone + 'static,
    Resp: Message + 'static,
{
    let fq = args
        .resolve_service(id, &format!("~/{name}"))
        .map_err(|e| NodeError(format!("service {name}: {e}")))?;
    let n = Name::parse(&fq).map_err(|e| NodeError(format!("service {fq}: {e}")))?;
    node.create_server(
        ServiceMapping::Enhanced,
        &n,
        &ServiceTypeName::new("rcl_interfaces", ty),
        qos::SERVICES,
        qos::SERVICES,
    )
    .map_err(|e| NodeError(format!("service {fq}: {e}")))
}

impl ParamServices {
    #[allow(clippy::too_many_arguments)]
    pub fn create(
        node: &mut Node,
        args: &RosArgs,
        id: &NodeIdentity,
        table: Arc<Mutex<ParamTable>>,
        changes: Changes,
        logger: RosLogger,
        clock: NodeClock,
    ) -> Result<Self, NodeError> {
        let topic = node
            .create_topic(
                &Name::new("/", "parameter_events")
                    .map_err(|e| NodeError(format!("parameter_events: {e}")))?,
                MessageTypeName::new("rcl_interfaces", "ParameterEvent"),
                &qos::PARAMETER_EVENTS,
            )
            .map_err(|e| NodeError(format!("parameter_events: {e}")))?;
        let events = node
            .create_publisher(&topic, Some(qos::PARAMETER_EVENTS))
            .map_err(|e| NodeError(format!("parameter_events: {e}")))?;
        Ok(ParamServices {
            get: server(node, args, id, "get_parameters", "GetParameters")?,
            get_types: server(node, args, id, "get_parameter_types", "GetParameterTypes")?,
            list: server(node, args, id, "list_parameters", "ListParameters")?,
            describe: server(node, args, id, "describe_parameters", "DescribeParameters")?,
            set: server(node, args, id, "set_parameters", "SetParameters")?,
            set_atomic: server(
                node,
                args,
                id,
                "set_parameters_atomically",
                "SetParametersAtomically",
            )?,
            events,
            table,
            changes,
            logger,
            clock,
            fqn: id.fully_qualified_name(),
        })
    }

    fn table(&self) -> std::sync::MutexGuard<'_, ParamTable> {
        self.table.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn on_get(&self, req: GetParametersRequest) -> GetParametersResponse {
        requests::get(&self.table(), &req)
    }

    fn on_get_types(&self, req: GetParameterTypesRequest) -> GetParameterTypesResponse {
        requests::get_types(&self.table(), &req)
    }

    fn on_list(&self, req: ListParametersRequest) -> ListParametersResponse {
        requests::list(&self.table(), &req)
    }

    fn on_describe(&self, req: DescribeParametersRequest) -> DescribeParametersResponse {
        requests::describe(&self.table(), &req)
    }

    fn accepted(&self, changed: Vec<(String, ParamValue)>) {
        if changed.is_empty() {
            return;
        }
        for (n, v) in &changed {
            self.logger.info(&format!("parameter {n} set to {v}"));
        }
        let event = raw::ParameterEvent {
            stamp: {
                let t = self.clock.now();
                ros2_client::builtin_interfaces::Time::new(t.sec, t.nanosec)
            },
            node: self.fqn.clone(),
            new_parameters: vec![],
            changed_parameters: changed
                .iter()
                .map(|(n, v)| raw::Parameter {
                    name: n.clone(),
                    value: wire::to_raw(v),
                })
                .collect(),
            deleted_parameters: vec![],
        };
        if self.events.publish(event).is_err() {
            self.logger.warn("a parameter event could not be published");
        }
        let _ = self.changes.send(changed);
    }

    fn refused(&self, name: &str, reason: &str) {
        self.logger
            .warn(&format!("parameter {name} not set: {reason}"));
    }

    fn on_set(&self, req: SetParametersRequest) -> SetParametersResponse {
        let out = requests::set(&mut self.table(), &req);
        for (name, reason) in &out.refused {
            self.refused(name, reason);
        }
        self.accepted(out.changed);
        out.response
    }

    fn on_set_atomically(&self, req: SetParametersRequest) -> SetParametersAtomicallyResponse {
        let out = requests::set_atomically(&mut self.table(), &req);
        for (_, e) in &out.refused {
            self.logger.warn(&format!(
                "parameters not set (atomically, none applied): {e}"
            ));
        }
        self.accepted(out.changed);
        out.response
    }

    fn sent<E: std::fmt::Debug>(&self, service: &str, r: Result<(), E>) {
        if let Err(e) = r {
            self.logger.error(&format!(
                "parameter service {service}: reply not sent: {e:?}"
            ));
        }
    }

    /// Serves requests until the future is dropped (the node's runtime shuts down) or every
    /// request stream has ended.
    pub async fn serve(self) {
        let mut get = self.get.receive_request_stream();
        let mut get_types = self.get_types.receive_request_stream();
        let mut list = self.list.receive_request_stream();
        let mut describe = self.describe.receive_request_stream();
        let mut set = self.set.receive_request_stream();
        let mut set_atomic = self.set_atomic.receive_request_stream();
        // `next()` on these streams is cancel-safe: a branch that loses the race keeps its
        // request in the DDS reader for the next round. An ended stream is fused (it keeps
        // answering None), so its branch is disabled; `else` runs once all have ended.
        loop {
            tokio::select! {
                Some(r) = get.next() => if let Ok((id, req)) = r {
                    let resp = self.on_get(req);
                    self.sent("get", self.get.async_send_response(id, resp).await);
                },
                Some(r) = get_types.next() => if let Ok((id, req)) = r {
                    let resp = self.on_get_types(req);
                    self.sent("get_types", self.get_types.async_send_response(id, resp).await);
                },
                Some(r) = list.next() => if let Ok((id, req)) = r {
                    let resp = self.on_list(req);
                    self.sent("list", self.list.async_send_response(id, resp).await);
                },
                Some(r) = describe.next() => if let Ok((id, req)) = r {
                    let resp = self.on_describe(req);
                    self.sent("describe", self.describe.async_send_response(id, resp).await);
                },
                Some(r) = set.next() => if let Ok((id, req)) = r {
                    let resp = self.on_set(req);
                    self.sent("set", self.set.async_send_response(id, resp).await);
                },
                Some(r) = set_atomic.next() => if let Ok((id, req)) = r {
                    let resp = self.on_set_atomically(req);
                    self.sent("set_atomic", self.set_atomic.async_send_response(id, resp).await);
                },
                else => break,
            }
        }
    }
}
