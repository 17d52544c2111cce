"""Every ROS process a test starts gets loopback-only discovery and its own domain id."""
import os

import pytest

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(100 + os.getpid() % 100))


@pytest.fixture
def ros_env(request):
    """An environment for a child process: LOCALHOST discovery, a domain of this test's own."""
    from formation_control.ros.ros_env import private_domain_env
    return private_domain_env()
