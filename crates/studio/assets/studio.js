function api(){}
